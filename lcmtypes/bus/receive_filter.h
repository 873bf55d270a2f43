#pragma once

// The kernel-side receive filter of a udpm bus (docs/RUNTIME.md, "The lockstep stack").
//
// LCM 1.3.1's udpm transport joins one multicast group per process, so every process takes every
// datagram of the bus: its receive thread wakes, selects, reads the datagram and only then drops a
// channel it has no subscription for. On loopback the sender pays the delivery to every socket,
// wake-ups included. A classic BPF program on LCM's receive socket (SO_ATTACH_FILTER) drops those
// datagrams in the kernel, before they are queued: nobody wakes for them. What reaches LCM is
// exactly what it would have dispatched, in the same order; no message changes.
//
// The program reads LCM's wire header (the payload after the 8-byte UDP header):
//  - "LC02" (a message in one datagram): the channel name follows the 8-byte header;
//  - "LC03" (a fragment): fragment 0 carries the channel after the 20-byte header; any later
//    fragment carries no channel and is accepted (LCM discards it when it kept no fragment 0);
//  - anything else is accepted, so that LCM sees and counts it as before.
// A datagram of a short-message or fragment-0 layout is accepted when its channel is one of the
// names, byte for byte up to its terminating NUL.

#include <cstdint>
#include <string>
#include <vector>

#include <linux/filter.h>
#include <netinet/in.h>

namespace dbhg::bus {

/// The BPF program accepting exactly `channels` (each 1 to 63 bytes, no NUL). Empty, or a name
/// outside that: accepts every datagram.
std::vector<sock_filter> BuildChannelFilter(const std::vector<std::string>& channels);

/// The program that drops every datagram.
std::vector<sock_filter> DropAllFilter();

/// The UDP sockets of this process bound to `port` (IPv4, any address), as file descriptors.
std::vector<int> SocketsBoundTo(std::uint16_t port);

/// Attaches `program` to socket `fd` (replacing any filter), or with an empty program removes
/// the filter. @return false with `*error` set when the kernel refused.
bool AttachFilter(int fd, const std::vector<sock_filter>& program, std::string* error);

/// The datagrams the kernel dropped on socket `fd` (the filter's and a full buffer's:
/// SO_MEMINFO's drop count), or -1 when it cannot tell.
std::int64_t SocketDrops(int fd);

/// The multicast group of a udpm LCM URL (`udpm://GROUP:PORT?...`; LCM's default group when
/// `url` is empty). @return false when `url` is not udpm or the group is not an IPv4 address.
bool UdpmGroup(const std::string& url, in_addr* group);

/// Makes LCM's own receive socket `fd` take nothing more from the bus of `url`: a filter that
/// drops everything, and out of the group (IP_MULTICAST_ALL off, the membership dropped) so that
/// the kernel does not even copy the bus's datagrams to it. @return false when the filter failed.
bool SilenceSocket(int fd, const std::string& url, std::string* error);

/// The port of a udpm LCM URL (`udpm://GROUP:PORT?...`, LCM's default 7667 when none is given),
/// or 0 when `url` is not udpm.
std::uint16_t UdpmPort(const std::string& url);

}  // namespace dbhg::bus
