#include "block_jobs.hpp"

#include <cinttypes>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <tbb/global_control.h>

#include "cli_checks.hpp"
#include "mesher_options.hpp"
#include "progress.hpp"
#include "stopwatch.hpp"
#include "surface_pipeline.hpp"
#include "skinmesh/io/molecule.hpp"
#include "skinmesh/io/surface_mesh_io.hpp"

namespace skinmesh::apps {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

namespace {

constexpr const char* kProgram = "skinmesh";
constexpr const char* kPlanFormat = "skinmesh block plan 1";

std::string hex(std::uint64_t value) {
  char text[17];
  std::snprintf(text, sizeof text, "%016" PRIx64, value);
  return text;
}

// The plan as plan.json holds it: the input as every report gives it (with the format read and
// the atoms kept), the mesher and block options, the grid, its rounds and the fingerprint.
Json plan_json(const BlockPlan& plan, const io::Molecule& molecule) {
  Json rounds = Json::array();
  for (int c = 0; c < 8; ++c) rounds.push_back(plan.grid.of_colour(c));
  Json mesher = mesher_options_json(plan.rub);
  mesher["block_width"] = plan.rub.block_width;
  mesher["block_axes"] = plan.rub.block_axes;
  return Json{{"format", kPlanFormat},
              {"program", kProgram},
              {"input", input_json(plan.input, molecule.format, molecule.size())},
              {"mesher", mesher},
              {"fingerprint", hex(plan.fingerprint)},
              {"blocks", plan.grid.size()},
              {"cuts", plan.grid.cuts},
              {"rounds", rounds}};
}

// One line a round: the blocks of that colour, for a launcher's loop.
std::string rounds_text(const surface::BlockGrid& grid) {
  std::string text;
  for (int c = 0; c < 8; ++c) {
    std::string line;
    for (const std::size_t b : grid.of_colour(c)) line += (line.empty() ? "" : " ") + std::to_string(b);
    text += line + "\n";
  }
  return text;
}

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw io::InputError(path, 0, "cannot open");
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw io::InputError(path, 0, "read failed");
  return bytes;
}

// Reads the block results in dir for the surface library, remembering the last file read so
// that an error in what it held names it.
class ResultFiles {
 public:
  ResultFiles(std::string dir, const surface::BlockGrid& grid, std::optional<std::size_t> reader)
      : dir_(std::move(dir)), grid_(grid), reader_(reader) {}
  std::string operator()(std::size_t k) {
    last_ = block_result_path(dir_, k);
    if (!fs::exists(last_))
      throw io::InputError(last_, 0,
                           "missing: block " + std::to_string(k) + " (round " + std::to_string(grid_.colour(k)) + ")" +
                               (reader_ ? " must run before block " + std::to_string(*reader_) + " (round " +
                                              std::to_string(grid_.colour(*reader_)) + ")"
                                        : std::string(" has not run")));
    return read_bytes(last_);
  }
  const std::string& last() const { return last_; }

 private:
  std::string dir_;
  const surface::BlockGrid& grid_;
  std::optional<std::size_t> reader_;  // the job reading them, if not the merge
  std::string last_;
};

// The model, options and grid of this run against the plan's: a molecule file changed since
// the plan is refused, not meshed into a mixture.
void check_fingerprint(const std::string& dir, const BlockPlan& plan, const surface::SkinModel& model,
                       const surface::RubParameters& params) {
  if (surface::block_job_fingerprint(model, params, plan.grid) != plan.fingerprint)
    throw io::InputError(block_plan_path(dir), 0,
                         "planned for another molecule or other options than " + plan.input.path +
                             " holds now (the file changed since the plan?); make the plan again");
}

template <class T>
T plan_field(const Json& j, const char* key, const std::string& path) {
  if (!j.contains(key)) throw io::InputError(path, 0, std::string("not a block plan: no \"") + key + "\"");
  try {
    return j.at(key).get<T>();
  } catch (const Json::exception&) {
    throw io::InputError(path, 0, std::string("not a block plan: \"") + key + "\" of the wrong kind");
  }
}

// The molecule of the plan, read with its options, with the reader's warnings shown.
io::Molecule read_plan_molecule(const MoleculeInput& input, bool quiet, Progress& progress) {
  progress.begin("reading " + input.path);
  io::Molecule molecule = read_input_molecule(input);
  progress.end();
  if (!quiet) print_warnings(molecule, kProgram);
  return molecule;
}

// --- skinmesh blocks plan ---

struct PlanOptions {
  MoleculeInput input;
  surface::RubParameters rub;
  std::string dir;
  bool quiet = false;
};

int run_plan(const PlanOptions& o) {
  std::optional<tbb::global_control> threads;
  if (o.rub.threads > 0)
    threads.emplace(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(o.rub.threads));
  Progress progress(kProgram, o.quiet);
  const io::Molecule molecule = read_plan_molecule(o.input, o.quiet, progress);
  BlockPlan plan;
  plan.input = o.input;
  plan.input.path = fs::absolute(o.input.path).lexically_normal().string();
  plan.rub = o.rub;
  plan.rub.retain_triangulation = false;
  SurfacePipelineHooks hooks;
  hooks.progress = &progress;
  hooks.check_model = [&](const surface::SkinModel& model) { check_block_width(model, plan.rub); };
  hooks.mesh_phase = "planning the blocks";
  hooks.mesh = [&](const surface::SkinModel& model, const surface::SkinTopology& topology,
                   const surface::RubParameters& params) {
    try {
      plan.grid = surface::plan_block_grid(model, topology, params);
    } catch (const std::invalid_argument& e) {
      throw CLI::ValidationError("--block-width", e.what());
    }
    plan.fingerprint = surface::block_job_fingerprint(model, params, plan.grid);
    return surface::RubResult{};
  };
  mesh_molecule_surface(molecule, plan.input.skin_parameters(), plan.rub, hooks);
  std::error_code error;
  fs::create_directories(o.dir, error);
  if (error) throw io::OutputError(o.dir, "cannot create the plan's folder: " + error.message());
  // rounds.txt first: plan.json appearing last means the plan is complete.
  io::write_text_file((fs::path(o.dir) / "rounds.txt").string(), rounds_text(plan.grid));
  io::write_text_file(block_plan_path(o.dir), plan_json(plan, molecule).dump(2) + "\n");
  std::cout << kProgram << ": " << plan.grid.size() << " blocks (" << plan.grid.cuts[0].size() + 1 << " x "
            << plan.grid.cuts[1].size() + 1 << " x " << plan.grid.cuts[2].size() + 1 << ") planned in " << o.dir
            << "\n"
            << kProgram << ": run `" << kProgram << " blocks job " << o.dir
            << " K` for every K of each line of rounds.txt (a line's jobs at once, the lines in turn), then `"
            << kProgram << " blocks merge " << o.dir << " -o MESH`\n";
  return 0;
}

// --- skinmesh blocks job ---

struct JobOptions {
  std::string dir;
  std::size_t block = 0;
  surface::RubParameters rub;  // only its threads (--threads)
  bool quiet = false;
};

int run_job(const JobOptions& o) {
  std::optional<tbb::global_control> threads;
  if (o.rub.threads > 0)
    threads.emplace(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(o.rub.threads));
  const Stopwatch clock;
  const BlockPlan plan = read_block_plan(o.dir);
  if (o.block >= plan.grid.size())
    throw CLI::ValidationError("BLOCK", "is " + std::to_string(o.block) + "; the plan in " + o.dir + " has blocks 0 to " +
                                            std::to_string(plan.grid.size() - 1));
  Progress progress(kProgram, o.quiet);
  const io::Molecule molecule = read_plan_molecule(plan.input, o.quiet, progress);
  surface::RubParameters params = plan.rub;
  params.threads = o.rub.threads;
  std::string result;
  ResultFiles files(o.dir, plan.grid, o.block);
  SurfacePipelineHooks hooks;
  hooks.progress = &progress;
  hooks.mesh_phase = "sampling block " + std::to_string(o.block);
  hooks.mesh = [&](const surface::SkinModel& model, const surface::SkinTopology& topology,
                   const surface::RubParameters& p) {
    check_fingerprint(o.dir, plan, model, p);
    try {
      result = surface::run_block_job(model, topology, p, plan.grid, o.block, std::ref(files));
    } catch (const surface::BlockJobError& e) {
      throw io::InputError(files.last(), 0, e.what());
    }
    return surface::RubResult{};
  };
  mesh_molecule_surface(molecule, plan.input.skin_parameters(), params, hooks);
  const std::string path = block_result_path(o.dir, o.block);
  io::write_text_file(path, result);  // bytes: POSIX streams do not translate them
  std::cout << kProgram << ": block " << o.block << " of " << plan.grid.size() << " (round " << plan.grid.colour(o.block)
            << ") -> " << path << " (" << result.size() << " bytes, " << static_cast<int>(clock.seconds() * 10) / 10.0
            << " s)\n";
  return 0;
}

}  // namespace

std::string block_plan_path(const std::string& dir) { return (fs::path(dir) / "plan.json").string(); }

std::string block_result_path(const std::string& dir, std::size_t block) {
  return (fs::path(dir) / ("block_" + std::to_string(block) + ".bin")).string();
}

BlockPlan read_block_plan(const std::string& dir) {
  const std::string path = block_plan_path(dir);
  if (!fs::exists(path)) throw io::InputError(path, 0, "no block plan here (make one with `skinmesh blocks plan`)");
  Json j;
  try {
    j = Json::parse(read_bytes(path));
  } catch (const Json::parse_error& e) {
    throw io::InputError(path, 0, std::string("not a block plan: ") + e.what());
  }
  if (!j.is_object() || plan_field<std::string>(j, "format", path) != kPlanFormat)
    throw io::InputError(path, 0, std::string("not a block plan of this version (\"format\": \"") + kPlanFormat + "\")");
  BlockPlan plan;
  const Json input = plan_field<Json>(j, "input", path), mesher = plan_field<Json>(j, "mesher", path);
  plan.input.path = plan_field<std::string>(input, "path", path);
  plan.input.format = plan_field<std::string>(input, "format_option", path);
  plan.input.keep_water = plan_field<bool>(input, "keep_water", path);
  plan.input.model = plan_field<int>(input, "model", path);
  plan.input.probe = plan_field<double>(input, "probe", path);
  plan.input.shrink = plan_field<double>(input, "shrink", path);
  plan.rub.epsilon = plan_field<double>(mesher, "epsilon", path);
  plan.rub.gamma = plan_field<double>(mesher, "gamma", path);
  plan.rub.placement_factor = plan_field<double>(mesher, "placement_factor", path);
  plan.rub.scaffold = plan_field<bool>(mesher, "scaffold", path);
  plan.rub.scaffold_clearance = plan_field<double>(mesher, "scaffold_clearance", path);
  plan.rub.block_width = plan_field<double>(mesher, "block_width", path);
  plan.rub.block_axes = plan_field<int>(mesher, "block_axes", path);
  plan.rub.retain_triangulation = false;
  plan.grid.cuts = plan_field<std::array<std::vector<double>, 3>>(j, "cuts", path);
  const std::string fingerprint = plan_field<std::string>(j, "fingerprint", path);
  try {
    std::size_t used = 0;
    plan.fingerprint = std::stoull(fingerprint, &used, 16);
    if (used != fingerprint.size()) throw std::invalid_argument(fingerprint);
  } catch (const std::exception&) {
    throw io::InputError(path, 0, "not a block plan: a fingerprint that is not hexadecimal");
  }
  return plan;
}

surface::RubResult merge_block_results(const std::string& dir, const BlockPlan& plan, const surface::SkinModel& model,
                                       const surface::SkinTopology& topology, const surface::RubParameters& params) {
  check_fingerprint(dir, plan, model, params);
  ResultFiles files(dir, plan.grid, std::nullopt);
  try {
    return surface::merge_block_jobs(model, topology, params, plan.grid, std::ref(files));
  } catch (const surface::BlockJobError& e) {
    throw io::InputError(files.last(), 0, e.what());
  }
}

void add_block_plan_command(CLI::App& blocks, std::function<int()>& selected) {
  CLI::App* command = blocks.add_subcommand(
      "plan", "Choose the grid of blocks for a molecule and write the plan (plan.json, rounds.txt) into DIR");
  auto o = std::make_shared<PlanOptions>();
  add_molecule_options(*command, o->input);
  command->add_option("DIR", o->dir, "The plan's folder (made if missing); the jobs' results go there too")->required();
  add_mesher_options(*command, o->rub);
  add_block_options(*command, o->rub);
  command->add_flag("-q,--quiet", o->quiet, "No progress lines and no reader warnings on stderr (errors still show)");
  command->callback([o, &selected] {
    check_mesher_options(o->rub);
    selected = [o] { return run_plan(*o); };
  });
}

void add_block_job_command(CLI::App& blocks, std::function<int()>& selected) {
  CLI::App* command = blocks.add_subcommand(
      "job", "Sample block BLOCK of the plan in DIR (its round's earlier rounds done) and write DIR/block_BLOCK.bin");
  auto o = std::make_shared<JobOptions>();
  command->add_option("DIR", o->dir, "The plan's folder")->required();
  command->add_option("BLOCK", o->block, "The block to sample (a number from rounds.txt)")->required();
  add_threads_option(*command, o->rub);
  command->add_flag("-q,--quiet", o->quiet, "No progress lines and no reader warnings on stderr (errors still show)");
  command->callback([o, &selected] { selected = [o] { return run_job(*o); }; });
}

}  // namespace skinmesh::apps
