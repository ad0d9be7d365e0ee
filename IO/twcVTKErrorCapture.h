// SPDX-License-Identifier: BSD-3-Clause
// ErrorCapture: what a VTK reader or writer reports through vtkErrorMacro,
// kept for the twc::Error that explains the failure instead of printed on the
// console. Shared by the VTK adapter's readers and writers (IO/).
#ifndef twcVTKErrorCapture_h
#define twcVTKErrorCapture_h

#include <vtkAlgorithm.h>
#include <vtkCommand.h>
#include <vtkExecutive.h>

#include <cctype>
#include <string>

namespace twc
{

/// Collects what a reader or writer reports through vtkErrorMacro while it is
/// alive, so that the explanation ends up in the twc::Error instead of on the
/// console. The executive's own "returned failure" report is swallowed: it only
/// repeats that the algorithm failed, which the twc::Error already says.
class ErrorCapture
{
public:
  explicit ErrorCapture(vtkAlgorithm* algorithm)
    : Algorithm(algorithm)
    , Executive(algorithm->GetExecutive())
  {
    this->AlgorithmTag =
      this->Algorithm->AddObserver(vtkCommand::ErrorEvent, this, &ErrorCapture::OnError);
    this->ExecutiveTag =
      this->Executive->AddObserver(vtkCommand::ErrorEvent, this, &ErrorCapture::OnExecutiveError);
  }
  ~ErrorCapture()
  {
    this->Algorithm->RemoveObserver(this->AlgorithmTag);
    this->Executive->RemoveObserver(this->ExecutiveTag);
  }
  ErrorCapture(const ErrorCapture&) = delete;
  ErrorCapture& operator=(const ErrorCapture&) = delete;

  bool HasErrors() const { return !this->Message.empty(); }
  /// " (VTK says: ...)" with the first message, or nothing.
  std::string Details() const
  {
    return this->Message.empty() ? std::string() : " (VTK says: " + this->Message + ")";
  }

private:
  void OnError(vtkObject*, unsigned long, void* callData)
  {
    if (!this->Message.empty())
    {
      return;
    }
    // VTK formats "ERROR: In file, line N\nClass (0x...): text\n\n"; keep the text.
    std::string text = callData ? static_cast<const char*>(callData) : "";
    const std::size_t start = text.find("): ");
    if (start != std::string::npos)
    {
      text.erase(0, start + 3);
    }
    while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back())))
    {
      text.pop_back();
    }
    this->Message = text.empty() ? "an unspecified error" : text;
  }
  void OnExecutiveError(vtkObject*, unsigned long, void*) {}

  vtkAlgorithm* Algorithm;
  vtkExecutive* Executive;
  unsigned long AlgorithmTag = 0;
  unsigned long ExecutiveTag = 0;
  std::string Message;
};

} // namespace twc

#endif
