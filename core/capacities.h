#pragma once

// The controller's fixed capacities for one hierarchy, in one place. UBF_HIERARCHY's constants
// equal them (checked at compile time in lcmtypes/bus/hierarchy_codec.cc), and the message
// stays one UDP datagram with every one of them full (docs/CONTRACTS.md, "Hierarchy encoding").

namespace dbhg::core {

inline constexpr int kMaxNodes = 256;       ///< nodes of one hierarchy
inline constexpr int kMaxConditions = 256;  ///< monitored conditions of one hierarchy
inline constexpr int kMaxNodeParams = 16;   ///< parameters of one node or one condition
inline constexpr int kMaxNodeGates = 128;   ///< gate terms of one node
/// Distinct parameters, parameter references and gate terms summed over a hierarchy: what
/// bounds the encoded size (the per-node limits above do not bind before these). Gates get the
/// largest share: a plan's later sequence steps are gated on every earlier step's completion,
/// so gate terms grow with the square of the tasks (a 2,000-behavior library with 50 goals:
/// 159 nodes, 3,170 gate terms, 43 on one node).
inline constexpr int kMaxDistinctParams = 128;
inline constexpr int kMaxParamRefs = 2048;
inline constexpr int kMaxGates = 6144;

}  // namespace dbhg::core
