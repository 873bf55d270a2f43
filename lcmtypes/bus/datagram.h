#pragma once

// One LCM message in one IP datagram: what fits a link's MTU unfragmented (docs/LINKS.md, "What
// crosses the link"). Across a link that loses each fragment with probability p, a message of k
// fragments arrives whole with probability (1 - p)^k.

#include <cstddef>
#include <string_view>

namespace dbhg::bus {

/// The link's MTU: one IP datagram of 1,500 bytes carries an unfragmented LCM message.
inline constexpr std::size_t kLinkMtu = 1500;
/// IPv4 (20) and UDP (8) headers, and LCM 1.3.1's short-message header (magic and sequence).
inline constexpr std::size_t kIpUdpHeaderBytes = 20 + 8;
inline constexpr std::size_t kLcmShortHeaderBytes = 8;

/// Payload bytes one unfragmented datagram carries on `channel` (the name and its NUL go first).
constexpr std::size_t OneFragmentPayload(std::string_view channel) {
  return kLinkMtu - kIpUdpHeaderBytes - kLcmShortHeaderBytes - (channel.size() + 1);
}

/// IP fragments of a message of `payload` bytes on `channel` at kLinkMtu, as dbhg_linkemu counts
/// them (every fragment but the last carries a multiple of 8 bytes of the UDP datagram).
constexpr std::size_t Fragments(std::size_t payload, std::string_view channel) {
  const std::size_t ip_payload = 8 + kLcmShortHeaderBytes + channel.size() + 1 + payload;
  const std::size_t per_fragment = (kLinkMtu - 20) / 8 * 8;
  return (ip_payload + per_fragment - 1) / per_fragment;
}

}  // namespace dbhg::bus
