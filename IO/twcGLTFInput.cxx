// SPDX-License-Identifier: BSD-3-Clause
#include "twcGLTFInput.h"

#include "twcVTKErrorCapture.h"
#include "twcVTKSequence.h" // fromVTKDatasets

#include <vtkAppendPolyData.h>
#include <vtkCompositeDataIterator.h>
#include <vtkCompositeDataSet.h>
#include <vtkFloatArray.h>
#include <vtkGLTFDocumentLoader.h>
#include <vtkGLTFReader.h>
#include <vtkNew.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <set>
#include <vector>

namespace twc
{

namespace
{
std::string lower(std::string s)
{
  for (char& c : s)
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

/// The keyframe times of animation `index`: the union of its samplers'
/// input times, which the document loader reads with the model's buffers.
std::vector<double> keyframeTimes(const std::string& file, vtkIdType index)
{
  vtkNew<vtkGLTFDocumentLoader> loader;
  std::vector<char> buffer;
  if (!loader->LoadModelMetaDataFromFile(file) || !loader->LoadFileBuffer(file, buffer) ||
    !loader->LoadModelData(buffer))
  {
    throw Error("Cannot read the animations of " + file + ".");
  }
  const auto model = loader->GetInternalModel();
  std::set<double> times;
  if (index < static_cast<vtkIdType>(model->Animations.size()))
  {
    for (const auto& sampler : model->Animations[index].Samplers)
    {
      vtkFloatArray* input = sampler.InputData;
      for (vtkIdType k = 0; input && k < input->GetNumberOfValues(); ++k)
        times.insert(static_cast<double>(input->GetValue(k)));
    }
  }
  return std::vector<double>(times.begin(), times.end());
}

/// Every polydata leaf of the reader's output appended into one, in the
/// order of the blocks.
vtkSmartPointer<vtkPolyData> appendLeaves(vtkDataObject* output)
{
  vtkNew<vtkAppendPolyData> append;
  auto* composite = vtkCompositeDataSet::SafeDownCast(output);
  if (!composite)
  {
    return nullptr;
  }
  vtkSmartPointer<vtkCompositeDataIterator> it;
  it.TakeReference(composite->NewIterator());
  int leaves = 0;
  for (it->InitTraversal(); !it->IsDoneWithTraversal(); it->GoToNextItem())
  {
    if (auto* pd = vtkPolyData::SafeDownCast(it->GetCurrentDataObject()))
    {
      if (pd->GetNumberOfPoints() > 0)
      {
        append->AddInputData(pd);
        ++leaves;
      }
    }
  }
  if (leaves == 0)
  {
    return nullptr;
  }
  append->Update();
  auto result = vtkSmartPointer<vtkPolyData>::New();
  result->DeepCopy(append->GetOutput());
  return result;
}
} // namespace

bool isGLTFFile(const std::string& file)
{
  const std::string f = lower(file);
  const auto ends = [&](const char* e) {
    const std::string s(e);
    return f.size() >= s.size() && f.compare(f.size() - s.size(), s.size(), s) == 0;
  };
  return ends(".glb") || ends(".gltf");
}

Sequence readGLTF(const std::string& name, const GLTFOptions& options)
{
  // Given a path with "..", vtkGLTFReader (VTK 9.2) returns every frame in
  // the rest pose, as if no animation were enabled (measured on Fox.glb); a
  // normalised path reads the animation.
  std::error_code ec;
  const std::filesystem::path resolved = std::filesystem::weakly_canonical(name, ec);
  const std::string file = ec ? name : resolved.string();
  vtkNew<vtkGLTFReader> reader;
  const ErrorCapture errors(reader);
  reader->SetFileName(file.c_str());
  reader->UpdateInformation();
  if (errors.HasErrors())
  {
    throw Error("Cannot read the glTF file " + file + errors.Details() + ".");
  }
  const vtkIdType count = reader->GetNumberOfAnimations();
  std::string names;
  for (vtkIdType a = 0; a < count; ++a)
  {
    names += (a ? ", " : "") + std::to_string(a) + " '" + reader->GetAnimationName(a) + "'";
  }
  vtkIdType chosen = 0;
  if (!options.animation.empty())
  {
    const bool index = std::all_of(options.animation.begin(), options.animation.end(),
      [](char c) { return std::isdigit(static_cast<unsigned char>(c)); });
    chosen = -1;
    for (vtkIdType a = 0; a < count && chosen < 0; ++a)
    {
      if (index ? std::to_string(a) == options.animation : reader->GetAnimationName(a) == options.animation)
        chosen = a;
    }
    if (chosen < 0)
    {
      throw Error(file + " has no animation '" + options.animation + "'; " +
        (count ? "its animations are " + names : std::string("it has none")) + ".");
    }
  }
  if (!(options.fps >= 0) || !std::isfinite(options.fps))
  {
    throw Error("The frame rate must be a positive number of frames per second.");
  }

  std::vector<double> times;
  if (count == 0)
  {
    times.push_back(0.0); // a still model: one frame
  }
  else
  {
    for (vtkIdType a = 0; a < count; ++a)
    {
      if (a == chosen)
        reader->EnableAnimation(a);
      else
        reader->DisableAnimation(a);
    }
    times = keyframeTimes(file, chosen);
    if (options.fps > 0)
    {
      // From the first keyframe (an animation need not start at 0) by
      // 1 / fps to the end, and the end itself: the last pose is part of the
      // animation even off the grid.
      const double start = times.empty() ? 0.0 : times.front();
      const double end = times.empty() ? reader->GetAnimationDuration(chosen) : times.back();
      times.clear();
      for (long k = 0; start + static_cast<double>(k) / options.fps < end - 1e-6; ++k)
        times.push_back(start + static_cast<double>(k) / options.fps);
      times.push_back(end);
    }
    if (times.empty())
    {
      times.push_back(0.0);
    }
  }
  reader->SetApplyDeformationsToGeometry(true);

  std::vector<vtkSmartPointer<vtkPolyData>> frames;
  std::vector<vtkPointSet*> pointers;
  for (double t : times)
  {
    reader->UpdateTimeStep(t);
    if (errors.HasErrors())
    {
      throw Error("Cannot read " + file + " at t = " + std::to_string(t) + errors.Details() + ".");
    }
    vtkSmartPointer<vtkPolyData> frame = appendLeaves(reader->GetOutputDataObject(0));
    if (!frame)
    {
      throw Error(file + " holds no mesh with points.");
    }
    frames.push_back(frame);
    pointers.push_back(frame);
  }
  try
  {
    return fromVTKDatasets(pointers, times);
  }
  catch (const Error& e)
  {
    throw Error(file + ", animation " + std::to_string(chosen) + ": " + e.what());
  }
}

} // namespace twc
