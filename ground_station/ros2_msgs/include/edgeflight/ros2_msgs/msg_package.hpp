#pragma once
// The ROS 2 message package equivalent to EdgeFlight's IDL (runtime/ros2_names.hpp names it):
// one .msg per IDL struct, plus package.xml and a CMakeLists.txt that runs
// rosidl_generate_interfaces, written into the build tree from the IDL (never committed).
//
// Mapping (the CDR layout is the same on both sides: plain CDR, fields in order, enums as uint32):
//   unsigned long long -> uint64, unsigned long -> uint32, unsigned short -> uint16, long -> int32,
//   long long -> int64, short -> int16, float -> float32, double -> float64, boolean -> bool,
//   octet -> uint8, char -> char, string<N> -> string<=N, sequence<T,N> -> T[<=N], T[N] -> T[N]
//   (T[N][M] -> T[N*M], the same bytes), enum -> uint32 plus one constant per enumerator, IDL const
//   -> a constant of every message of its file, struct -> the message of that name.
// ROS 2 allows only lower-case field names, so fields are lower-cased (v_B_m_s -> v_b_m_s); the
// wire does not carry names, so the samples are the same.
#include <string>
#include <vector>

#include "edgeflight/introspection/type_model.hpp"

namespace edgeflight::ros2_msgs {

struct PackageFile {
  std::string path;  // relative to the package directory, e.g. "msg/ImuSample.msg"
  std::string text;
};

// The .msg text of struct `scoped_name` (e.g. "edgeflight::msg::ImuSample"). Throws
// std::invalid_argument naming the type and field for anything ROS 2 cannot express.
std::string msg_text(const introspection::TypeRegistry& registry, const std::string& scoped_name);

// "ImuSample" for "edgeflight::msg::ImuSample"; throws std::invalid_argument for a type outside
// the edgeflight::msg module or a name ROS 2 does not allow.
std::string msg_name(const std::string& scoped_name);

// Every file of the package for every struct of `registry`, version `version` (X.Y.Z).
std::vector<PackageFile> package_files(const introspection::TypeRegistry& registry, const std::string& version);

}  // namespace edgeflight::ros2_msgs
