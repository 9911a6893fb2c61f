// Van der Waals radii of the elements after A. Bondi, "van der Waals Volumes and Radii",
// J. Phys. Chem. 68 (1964) 441-451, Table I (the values in Angstrom as usually quoted from
// it). PDB and mmCIF files carry no radii, so their atoms get these.
#include <algorithm>
#include <array>
#include <string>
#include <string_view>
#include <utility>

#include "skinmesh/io/read_molecule.hpp"
#include "text_input.hpp"

namespace skinmesh::io {

namespace {

// Upper-case symbol -> radius. Bondi lists no value for many metals (Ca, Fe, Mn, Co, ...);
// those fall back to the caller's value rather than to a number of our invention.
constexpr std::array<std::pair<std::string_view, double>, 39> kBondi = {{
    {"H", 1.20},  {"D", 1.20},  // deuterium: an isotope of hydrogen, same electron cloud
    {"HE", 1.40}, {"LI", 1.82}, {"C", 1.70},  {"N", 1.55},  {"O", 1.52},  {"F", 1.47},
    {"NE", 1.54}, {"NA", 2.27}, {"MG", 1.73}, {"SI", 2.10}, {"P", 1.80},  {"S", 1.80},
    {"CL", 1.75}, {"AR", 1.88}, {"K", 2.75},  {"NI", 1.63}, {"CU", 1.40}, {"ZN", 1.39},
    {"GA", 1.87}, {"AS", 1.85}, {"SE", 1.90}, {"BR", 1.85}, {"KR", 2.02}, {"PD", 1.63},
    {"AG", 1.72}, {"CD", 1.58}, {"IN", 1.93}, {"SN", 2.17}, {"TE", 2.06}, {"I", 1.98},
    {"XE", 2.16}, {"PT", 1.72}, {"AU", 1.66}, {"HG", 1.55}, {"TL", 1.96}, {"PB", 2.02},
    {"U", 1.86},
}};

}  // namespace

double bondi_radius(const std::string& element, double fallback) {
  std::string symbol = detail::to_upper(detail::trim(element));
  auto found = std::find_if(kBondi.begin(), kBondi.end(), [&](const auto& entry) { return entry.first == symbol; });
  return found == kBondi.end() ? fallback : found->second;
}

}  // namespace skinmesh::io
