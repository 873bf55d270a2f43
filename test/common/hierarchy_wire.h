#pragma once

// Tests' view of UBF_HIERARCHY on the wire: a description as the codec's bytes, and as
// lcm-gen's own dbhg::ubf_hierarchy_t (decoded by lcm-gen's decoder from the codec's bytes), to
// craft messages the codec would refuse to write.

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/hierarchy_description.h"
#include "dbhg/ubf_hierarchy_t.hpp"
#include "lcmtypes/bus/hierarchy_codec.h"

namespace dbhg::test {

inline std::vector<std::uint8_t> Encode(const core::HierarchyDescription& d, bool clear = false) {
  bus::HierarchyEnvelope envelope;
  envelope.clear = clear;
  std::string error;
  std::vector<std::uint8_t> bytes = bus::EncodeHierarchy(envelope, d, &error);
  if (bytes.empty()) throw std::runtime_error("EncodeHierarchy: " + error);
  return bytes;
}

inline dbhg::ubf_hierarchy_t ToLcm(const core::HierarchyDescription& d, bool clear = false) {
  const std::vector<std::uint8_t> bytes = Encode(d, clear);
  dbhg::ubf_hierarchy_t m;
  const int n = static_cast<int>(bytes.size());
  if (m.decode(bytes.data(), 0, n) != n) throw std::runtime_error("lcm-gen cannot decode");
  return m;
}

inline std::vector<std::uint8_t> Encode(const dbhg::ubf_hierarchy_t& m) {
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(m.getEncodedSize()));
  if (m.encode(bytes.data(), 0, static_cast<int>(bytes.size())) != static_cast<int>(bytes.size())) {
    throw std::runtime_error("lcm-gen cannot encode");
  }
  return bytes;
}

}  // namespace dbhg::test
