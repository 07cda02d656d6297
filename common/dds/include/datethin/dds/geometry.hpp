#pragma once
// The IDL's geometry (datethin_Vector3, datethin_Quaternion) as Eigen values and back: the one
// conversion every service uses at its topic boundary. Header-only; the includer links Eigen.

#include "datethin.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace datethin::dds {

[[nodiscard]] inline Eigen::Vector3d to_eigen(const datethin_Vector3& v) {
  return {v.x, v.y, v.z};
}

[[nodiscard]] inline datethin_Vector3 to_idl(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}

// Not normalized: a caller that needs a unit quaternion checks or normalizes it.
[[nodiscard]] inline Eigen::Quaterniond to_eigen(const datethin_Quaternion& q) {
  return {q.w, q.x, q.y, q.z};
}

[[nodiscard]] inline datethin_Quaternion to_idl(const Eigen::Quaterniond& q) {
  return {q.w(), q.x(), q.y(), q.z()};
}

}  // namespace datethin::dds
