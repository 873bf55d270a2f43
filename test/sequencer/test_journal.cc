// dbhg_sequencer --journal (sequencer/apps/journal.h): a journal torn by a kill is read up to its
// last whole event and goes on from there, and a replay acts on the frames marked acted (and
// only those) and hands the node what was received for the frames after.

#include <catch2/catch.hpp>

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <stdlib.h>
#include <unistd.h>

#include "lcmtypes/bus/channels.h"
#include "lcmtypes/bus/lcm_log.h"
#include "sequencer/apps/journal.h"
#include "sequencer/apps/sequencer_node.h"
#include "sequencer/library_loader.h"
#include "test/lcmtypes/samples.h"

namespace dbhg::sequencer {
namespace {

std::string TempPath() {
  char dir[] = "/tmp/seq_journal_XXXXXX";
  REQUIRE(mkdtemp(dir) != nullptr);
  return std::string(dir) + "/sequencer.journal";
}

template <class T>
std::vector<std::uint8_t> Encode(const T& msg) {
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(msg.getEncodedSize()));
  msg.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  return bytes;
}

class Recorded : public NodeOutputs {
 public:
  void Hierarchy(const std::vector<std::uint8_t>&) override {}
  void HierarchyChunk(const std::uint8_t*, std::size_t) override {}
  void Devices(const dbhg::device_cmd_t&) override {}
  void Status(const dbhg::dbhg_status_t& msg) override {
    frames.push_back(msg.header.frame);
    charge_pct.push_back(msg.charge_pct);
  }
  std::vector<std::int64_t> frames;
  std::vector<double> charge_pct;
};

TEST_CASE("journal: a torn last event is dropped and the journal goes on after the whole ones",
          "[journal]") {
  const std::string path = TempPath();
  {
    bus::LcmLogWriter w;
    REQUIRE(w.Open(path));
    for (int i = 0; i < 3; ++i) w.WriteRaw("P2AT_POWER", "abcd", 4, i);
  }
  {
    // What a kill -9 in the middle of a write leaves: an event's start without its end.
    std::FILE* f = std::fopen(path.c_str(), "ab");
    REQUIRE(f != nullptr);
    const unsigned char torn[] = {0xED, 0xA1, 0xDA, 0x01, 0, 0, 0, 0, 0, 0};
    std::fwrite(torn, 1, sizeof torn, f);
    std::fclose(f);
  }
  std::string error;
  {
    SequencerJournal journal;
    REQUIRE(journal.Open(path, &error));
    CHECK(journal.previous().size() == 3);
    journal.MarkActed(7);
  }
  std::vector<bus::LogEvent> events;
  REQUIRE(bus::ReadLog(path, &events, &error));
  REQUIRE(events.size() == 4);
  CHECK(events[3].channel == kJournalActed);
  CHECK(std::string(events[3].data.begin(), events[3].data.end()) == "7");

  SequencerJournal unreadable;
  CHECK_FALSE(unreadable.Open("/nonexistent-dir/sequencer.journal", &error));
  CHECK(error.find("--journal") != std::string::npos);
}

TEST_CASE(
    "journal: a replay acts on the frames marked acted, and keeps the later inputs for "
    "their frame",
    "[journal]") {
  const Library library = LoadLibrary({std::string(DBHG_SEQ_FIXTURES) + "/scripts/lib.yaml"});
  std::vector<bus::LogEvent> events;
  auto add = [&](const char* channel, std::vector<std::uint8_t> data) {
    bus::LogEvent e;
    e.channel = channel;
    e.data = std::move(data);
    events.push_back(std::move(e));
  };
  for (std::int64_t k = 1; k <= 3; ++k) {
    dbhg::power_t power;
    samples::Fill(&power, k);
    if (k == 3) power.charge_pct = 55.0;
    add(bus::kChannelPower.name(), Encode(power));
    if (k == 3) break;  // killed before frame 3's P2AT_FRAME arrived
    dbhg::frame_t frame;
    samples::Fill(&frame, k);
    add(bus::kChannelFrame.name(), Encode(frame));
    // Frame 2 was received but not acted on (killed while acting): no mark.
    if (k == 1) add(kJournalActed, {'1'});
  }
  NodeOptions options;
  options.lockstep = true;
  options.id_base = 1;
  options.status_period_us = 50'000;  // a DBHG_STATUS every frame (0.1 s)
  Recorded outputs;
  SequencerNode node(&library, options, &outputs, nullptr);
  std::string error;
  auto bus = bus::Bus::Open("memq://", &error);
  REQUIRE(bus);
  NodeSubscriptions subscriptions(bus.get(), &node, true);
  CHECK(ReplayJournal(events, &node, &subscriptions) == 1);
  CHECK(node.first_hierarchy_id() == 1 + 1000 * 1);  // ids as the process before had them
  REQUIRE(outputs.frames == std::vector<std::int64_t>{1});
  // Frame 2 (republished to the new process) and 3 are acted on live, with the powers received
  // before the kill.
  for (std::int64_t k = 2; k <= 3; ++k) {
    dbhg::frame_t frame;
    samples::Fill(&frame, k);
    node.ActOnFrame(frame);
  }
  REQUIRE(outputs.frames == std::vector<std::int64_t>{1, 2, 3});
  CHECK(outputs.charge_pct[1] == Approx(87.5));
  CHECK(outputs.charge_pct[2] == Approx(55.0));
}

}  // namespace
}  // namespace dbhg::sequencer
