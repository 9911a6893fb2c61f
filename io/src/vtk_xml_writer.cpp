#include "vtk_xml_writer.hpp"

#include <stdexcept>

#include <vtkCallbackCommand.h>
#include <vtkCommand.h>
#include <vtkErrorCode.h>
#include <vtkExecutive.h>
#include <vtkNew.h>
#include <vtkXMLWriter.h>

namespace skinmesh::io::detail {

namespace {

void remember_error(vtkObject*, unsigned long, void* client_data, void* call_data) {
  auto* message = static_cast<std::string*>(client_data);
  if (message->empty()) *message = call_data ? static_cast<const char*>(call_data) : "unknown VTK error";
}

}  // namespace

void run_vtk_xml_writer(vtkXMLWriter* writer, const std::string& file) {
  std::string error_message;
  vtkNew<vtkCallbackCommand> on_error;
  on_error->SetCallback(remember_error);
  on_error->SetClientData(&error_message);
  writer->AddObserver(vtkCommand::ErrorEvent, on_error);
  writer->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, on_error);
  writer->SetFileName(file.c_str());
  writer->SetDataModeToBinary();
  writer->SetCompressorTypeToZLib();
  writer->SetHeaderTypeToUInt64();
  const int ok = writer->Write();
  const unsigned long code = writer->GetErrorCode();
  if (ok == 1 && code == vtkErrorCode::NoError) return;
  if (error_message.empty()) error_message = vtkErrorCode::GetStringFromErrorCode(code);
  throw std::runtime_error(error_message);
}

}  // namespace skinmesh::io::detail
