// SPDX-License-Identifier: BSD-3-Clause
// glTF 2.0 (.glb, .gltf) as an animated sequence, through ParaView's own
// vtkGLTFReader: one animation, sampled at its keyframe times or at a frame
// rate, skinning applied to the geometry, every mesh of the scene appended
// into one polydata per frame.
#ifndef twcGLTFInput_h
#define twcGLTFInput_h

#include "twcSequence.h"

#include <string>

namespace twc
{

struct GLTFOptions
{
  /// The animation: its name or its index; empty for the first.
  std::string animation;
  /// Frames per second to sample the animation at (from its first keyframe by
  /// 1 / fps up to its last, and the last itself); 0 for the animation's own
  /// keyframe times (the union of its samplers' input times).
  double fps = 0;
};

/// Whether `file` is named as a glTF file (.glb or .gltf).
bool isGLTFFile(const std::string& file);

/// The chosen animation of `file` as a sequence of polydata frames at its
/// times (in seconds from the animation's start). A model without animations
/// is one frame. The points are those vtkGLTFReader gives (a vertex is
/// repeated wherever its normals or texture coordinates differ, as ParaView
/// shows it); its point arrays (normals, texture coordinates, skinning
/// weights) travel as the other inputs' do. Throws twc::Error in words: an
/// unreadable file, an unknown animation (the names listed), a model whose
/// meshes change their points or cells over the animation.
Sequence readGLTF(const std::string& file, const GLTFOptions& options = {});

} // namespace twc

#endif
