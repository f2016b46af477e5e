// Writing the shaped (and posed) body: Wavefront OBJ of the posed surface with UVs, and glTF 2.0
// of the rest mesh skinned to the driving skeleton and its twist bones with the pose on their
// nodes, so Blender opens it with its armature (embedded buffer, one .gltf file, plus the base
// colour texture it may reference). Both in the body frame, metres.
#pragma once

#include <filesystem>
#include <vector>

#include <Eigen/Core>

#include "body/body_model.h"
#include "body/kinematics.h"

namespace doppel::body {

// `vertices` are posed positions indexed like the mesh (only surface vertices are read).
void write_obj(const std::filesystem::path& path, const Mesh& mesh, const std::vector<Eigen::Vector3d>& vertices);

// The rest surface is `body.vertices` (copy deformed vertices into a ShapedBody to write them).
// `texture_png`, if given, names an image file relative to the .gltf (glTF UV space: row 0 is
// v = 1, like TargetModel's textures) that becomes the body's base colour texture; the file
// itself is the caller's to write. Throws UsageError if it is absolute or climbs out with "..".
void write_gltf(const std::filesystem::path& path, const BodyModel& model, const ShapedBody& body, const Pose& pose,
                const std::filesystem::path& texture_png = {});

// Posed positions of every surface vertex (other entries keep their rest positions).
std::vector<Eigen::Vector3d> pose_mesh(const BodyModel& model, const ShapedBody& body, const Pose& pose);

}  // namespace doppel::body
