// UBF_HIERARCHY's codec (lcmtypes/bus/hierarchy_codec.h): a property test over random
// hierarchies (encode, decode, equal; lcm-gen's decoder reads the same message and re-encodes the
// same bytes), the full-capacity size, and what the decoder refuses.

#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "dbhg/ubf_hierarchy_t.hpp"
#include "lcmtypes/bus/hierarchy_codec.h"
#include "test/lcmtypes/samples.h"

namespace {

using dbhg::bus::DecodeStatus;
namespace core = dbhg::core;

std::string RandomName(std::mt19937* rng, int min_length) {
  static const char kChars[] = "abcdefghijklmnopqrstuvwxyz-_/0123456789ABCDEF";
  const int n = min_length + static_cast<int>((*rng)() % static_cast<unsigned>(32 - min_length));
  std::string s;
  for (int i = 0; i < n; ++i) s.push_back(kChars[(*rng)() % (sizeof(kChars) - 1)]);
  return s;
}

// A random hierarchy within every capacity: random pre-order tree, names of 0..31 bytes, numeric
// and text parameters drawn from a small pool (so that nodes share entries of the table), gates.
std::unique_ptr<core::HierarchyDescription> RandomHierarchy(std::mt19937* rng) {
  auto pick = [rng](int n) { return static_cast<int>((*rng)() % static_cast<unsigned>(n)); };
  auto p = std::make_unique<core::HierarchyDescription>();
  core::HierarchyDescription& d = *p;
  d.id = static_cast<std::int64_t>((*rng)()) << 20U | pick(1 << 20);
  d.name.Assign(RandomName(rng, 0));
  d.data_mask = pick(128);
  d.seed = (static_cast<std::uint64_t>((*rng)()) << 32U) | (*rng)();
  std::vector<core::Param> pool(static_cast<std::size_t>(1 + pick(60)));
  for (auto& param : pool) {
    param.name.Assign(RandomName(rng, 1));
    param.is_text = pick(3) == 0;
    if (param.is_text) {
      param.text.Assign(RandomName(rng, 0));
    } else {
      const int kind = pick(20);
      param.value = kind == 0   ? std::numeric_limits<double>::quiet_NaN()
                    : kind == 1 ? -0.0
                    : kind == 2 ? std::numeric_limits<double>::infinity()
                                : std::ldexp(static_cast<double>((*rng)()) - 2e9, pick(40) - 20);
    }
  }
  auto add_params = [&](core::Params* out, int budget) {
    const int n = pick(std::min(budget, core::kMaxNodeParams) + 1);
    for (int i = 0; i < n; ++i) {
      const core::Param& q = pool[static_cast<std::size_t>(pick(static_cast<int>(pool.size())))];
      if (q.is_text) {
        out->AddText(q.name.view(), q.text.view());  // a name already present is skipped
      } else {
        out->AddNumber(q.name.view(), q.value);
      }
    }
  };
  const int conditions = pick(core::kMaxConditions + 1);
  const int nodes = 1 + pick(core::kMaxNodes);
  const int refs_each = core::kMaxParamRefs / (nodes + conditions + 1);
  for (int i = 0; i < nodes; ++i) {
    core::NodeDescription* n = d.nodes.emplace();
    n->kind = pick(2) == 0 ? core::NodeKind::kArbiter : core::NodeKind::kBehavior;
    n->parent = i == 0 ? -1 : pick(i);
    n->type.Assign(RandomName(rng, 1));
    n->name.Assign(RandomName(rng, 0));
    n->rank = static_cast<std::int32_t>((*rng)());
    n->seq = pick(65536) - 32768;
    n->vote_min = static_cast<double>(static_cast<float>(pick(1000)) / 7.0F);
    n->vote_max = static_cast<double>(static_cast<float>(pick(1000)) / 3.0F);
    n->controls = pick(16);
    add_params(&n->params, refs_each);
    const int gates =
        conditions == 0 ? 0 : pick(std::min(core::kMaxGates / nodes, core::kMaxNodeGates) + 1);
    for (int g = 0; g < gates; ++g) {
      n->gates.push({static_cast<std::int16_t>(pick(conditions)), pick(2) == 0});
    }
  }
  for (int i = 0; i < conditions; ++i) {
    core::ConditionDescription* c = d.conditions.emplace();
    c->name.Assign(RandomName(rng, 1));
    add_params(&c->params, refs_each);
  }
  return p;
}

bool SameParams(const core::Params& a, const core::Params& b) {
  if (a.size() != b.size()) return false;
  for (int i = 0; i < a.size(); ++i) {
    if (!core::SameParam(a[i], b[i])) return false;
  }
  return true;
}

// Field-by-field equality; votes travel as float (the message's type).
void CheckSame(const core::HierarchyDescription& a, const core::HierarchyDescription& b) {
  CHECK(a.id == b.id);
  CHECK(a.name.view() == b.name.view());
  CHECK(a.data_mask == b.data_mask);
  CHECK(a.seed == b.seed);
  REQUIRE(a.nodes.size() == b.nodes.size());
  for (std::size_t i = 0; i < a.nodes.size(); ++i) {
    const core::NodeDescription& x = a.nodes[i];
    const core::NodeDescription& y = b.nodes[i];
    INFO("node " << i);
    CHECK(x.kind == y.kind);
    CHECK(x.parent == y.parent);
    CHECK(x.type.view() == y.type.view());
    CHECK(x.name.view() == y.name.view());
    CHECK(x.rank == y.rank);
    CHECK(x.seq == y.seq);
    CHECK(static_cast<float>(x.vote_min) == static_cast<float>(y.vote_min));
    CHECK(static_cast<float>(x.vote_max) == static_cast<float>(y.vote_max));
    CHECK(x.controls == y.controls);
    CHECK(SameParams(x.params, y.params));
    REQUIRE(x.gates.size() == y.gates.size());
    for (std::size_t g = 0; g < x.gates.size(); ++g) {
      CHECK(x.gates[g].condition == y.gates[g].condition);
      CHECK(x.gates[g].value == y.gates[g].value);
    }
  }
  REQUIRE(a.conditions.size() == b.conditions.size());
  for (std::size_t i = 0; i < a.conditions.size(); ++i) {
    CHECK(a.conditions[i].name.view() == b.conditions[i].name.view());
    CHECK(SameParams(a.conditions[i].params, b.conditions[i].params));
  }
}

struct Decoded {
  DecodeStatus status = DecodeStatus::kUndecodable;
  dbhg::bus::HierarchyEnvelope envelope;
  std::unique_ptr<core::HierarchyDescription> desc = std::make_unique<core::HierarchyDescription>();
  core::BuildError error;
};

std::unique_ptr<Decoded> Decode(const std::vector<std::uint8_t>& bytes) {
  auto out = std::make_unique<Decoded>();
  out->status = dbhg::bus::DecodeHierarchy(bytes.data(), bytes.size(), &out->envelope,
                                           out->desc.get(), &out->error);
  return out;
}

std::vector<std::uint8_t> LcmEncode(const dbhg::ubf_hierarchy_t& m) {
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(m.getEncodedSize()));
  REQUIRE(m.encode(bytes.data(), 0, static_cast<int>(bytes.size())) ==
          static_cast<int>(bytes.size()));
  return bytes;
}

}  // namespace

TEST_CASE("codec: random hierarchies round-trip, and lcm-gen reads the same message",
          "[lcmtypes][codec]") {
  std::mt19937 rng(20110701U);
  for (int trial = 0; trial < 200; ++trial) {
    INFO("trial " << trial);
    const auto d = RandomHierarchy(&rng);
    dbhg::bus::HierarchyEnvelope envelope;
    envelope.utime = static_cast<std::int64_t>(rng());
    envelope.seq = trial;
    envelope.frame = trial * 3;
    envelope.clear = trial % 17 == 0;
    std::string error;
    const std::vector<std::uint8_t> bytes = dbhg::bus::EncodeHierarchy(envelope, *d, &error);
    INFO(error);
    REQUIRE(!bytes.empty());
    CHECK(bytes.size() <= dbhg::bus::kMaxHierarchyBytes);

    const auto back = Decode(bytes);
    INFO(back->error.detail.c_str());
    REQUIRE(back->status == DecodeStatus::kOk);
    CHECK(back->envelope.utime == envelope.utime);
    CHECK(back->envelope.seq == envelope.seq);
    CHECK(back->envelope.frame == envelope.frame);
    CHECK(back->envelope.clear == envelope.clear);
    CheckSame(*d, *back->desc);

    // lcm-gen's decoder (same fingerprint) reads it, and its encoder writes the same bytes.
    dbhg::ubf_hierarchy_t m;
    REQUIRE(m.decode(bytes.data(), 0, static_cast<int>(bytes.size())) ==
            static_cast<int>(bytes.size()));
    // Its shape passes the bus's check; the random values may not (NaN parameters, inverted vote
    // ranges: the codec carries any value, the meaning check and the controller judge them).
    const char* why = dbhg::bus::Check(m);
    INFO((why == nullptr ? "accepted" : why));
    CHECK((why == nullptr || std::string(why).find("not finite") != std::string::npos ||
           std::string(why).find("vote range") != std::string::npos));
    CHECK(m.node_count == static_cast<int>(d->nodes.size()));
    CHECK(LcmEncode(m) == bytes);
  }
}

TEST_CASE("codec: the full-capacity hierarchy is the largest message and one datagram",
          "[lcmtypes][codec]") {
  const auto full = dbhg::samples::FullHierarchy();
  const core::WireTotals totals = core::CountWireTotals(*full);
  CHECK(totals.distinct_params == core::kMaxDistinctParams);
  CHECK(totals.param_refs == core::kMaxParamRefs);
  CHECK(totals.gates == core::kMaxGates);
  const std::vector<std::uint8_t> bytes = dbhg::samples::HierarchyBytes();
  CHECK(bytes.size() == dbhg::bus::kMaxHierarchyBytes);
  CHECK(bytes.size() + dbhg::bus::kMaxChannelName + 1 + 8 < 65499);
  const auto back = Decode(bytes);
  REQUIRE(back->status == DecodeStatus::kOk);
  CheckSame(*full, *back->desc);

  // One distinct parameter more does not fit the table, and the encoder says so.
  full->conditions[0].params.AddNumber("one_more", 1.0);
  std::string error;
  CHECK(dbhg::bus::EncodeHierarchy({}, *full, &error).empty());
  CHECK(error.find("distinct parameters") != std::string::npos);
}

TEST_CASE("codec: a small hierarchy is a small datagram", "[lcmtypes][codec]") {
  core::HierarchyDescription d;
  d.id = 5;
  d.name.Assign("Drop");
  core::NodeDescription* root = d.nodes.emplace();
  REQUIRE(root != nullptr);
  root->kind = core::NodeKind::kArbiter;
  root->type.Assign("highest_activation");
  core::NodeDescription* leaf = d.nodes.emplace();
  REQUIRE(leaf != nullptr);
  leaf->parent = 0;
  leaf->type.Assign("release");
  leaf->name.Assign("Release");
  core::ConditionDescription* carrying = d.conditions.emplace();
  REQUIRE(carrying != nullptr);  // (and GCC's -Wnull-dereference knows it)
  carrying->name.Assign("carrying");
  leaf->gates.push({0, true});
  std::string error;
  const auto bytes = dbhg::bus::EncodeHierarchy({}, *dbhg::samples::SmallHierarchy(), &error);
  // 91 bytes of envelope, two nodes of 30 and 34, one condition, one gate.
  CHECK(bytes.size() < 200);
}

TEST_CASE("codec: truncated, foreign or padded datagrams are undecodable", "[lcmtypes][codec]") {
  std::mt19937 rng(7U);
  const auto d = RandomHierarchy(&rng);
  std::string error;
  const std::vector<std::uint8_t> bytes = dbhg::bus::EncodeHierarchy({}, *d, &error);
  REQUIRE(!bytes.empty());
  for (std::size_t n = 0; n < bytes.size(); n += 1 + n / 64) {
    const std::vector<std::uint8_t> prefix(bytes.begin(), bytes.begin() + static_cast<long>(n));
    INFO("prefix of " << n << " bytes");
    CHECK(Decode(prefix)->status == DecodeStatus::kUndecodable);
  }
  auto longer = bytes;
  longer.push_back(0);
  CHECK(Decode(longer)->status == DecodeStatus::kUndecodable);
  auto foreign = bytes;
  foreign[3] ^= 0x40U;  // another fingerprint
  CHECK(Decode(foreign)->status == DecodeStatus::kUndecodable);
}

TEST_CASE("codec: counts, names and indexes beyond the capacities are rejected with the id",
          "[lcmtypes][codec]") {
  const auto full = dbhg::samples::FullHierarchy();
  dbhg::ubf_hierarchy_t m;
  dbhg::samples::Fill(&m);
  auto expect = [&](const dbhg::ubf_hierarchy_t& bad, core::RejectReason reason,
                    const char* fragment) {
    const auto out = Decode(LcmEncode(bad));
    INFO(out->error.detail.c_str());
    CHECK(out->status == DecodeStatus::kRejected);
    CHECK(out->desc->id == full->id);
    CHECK(out->error.reason == reason);
    CHECK(std::strstr(out->error.detail.c_str(), fragment) != nullptr);
  };
  {
    auto bad = m;
    bad.node_count = core::kMaxNodes + 1;
    bad.nodes.push_back(bad.nodes.back());
    expect(bad, core::RejectReason::kCapacity, "node_count 257");
  }
  {
    auto bad = m;
    bad.nodes[3].gate_count = core::kMaxNodeGates + 1;
    bad.nodes[3].gates.resize(core::kMaxNodeGates + 1);
    expect(bad, core::RejectReason::kCapacity, "gate_count 129");
  }
  {
    auto bad = m;
    bad.conditions[2].params[0] = 300;  // the table has 128 entries
    expect(bad, core::RejectReason::kParameter, "parameter index 300");
  }
  {
    auto bad = m;
    bad.nodes[1].params[1] = bad.nodes[1].params[0];
    expect(bad, core::RejectReason::kParameter, "given twice");
  }
  {
    auto bad = m;
    bad.nodes[1].type_size = 40;
    bad.nodes[1].type.assign(40, 'a');
    expect(bad, core::RejectReason::kName, "node 1");
  }
  {
    auto bad = m;
    bad.conditions[0].name[4] = 0;
    expect(bad, core::RejectReason::kName, "condition 0");
  }
}
