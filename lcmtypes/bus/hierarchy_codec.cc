#include "lcmtypes/bus/hierarchy_codec.h"

#include <array>
#include <cstring>
#include <stdexcept>

#include "core/vocabulary.h"
#include "dbhg/ubf_hierarchy_t.hpp"
#include "lcmtypes/bus/hierarchy_input.h"
#include "lcmtypes/bus/limits.h"

namespace dbhg::bus {
namespace {

using core::BuildError;
using core::RejectReason;
using H = dbhg::ubf_hierarchy_t;

// The message's constants are the core's capacities and vocabulary bits.
static_assert(core::kMaxNodes == H::MAX_NODES && core::kMaxConditions == H::MAX_CONDITIONS);
static_assert(core::kMaxDistinctParams == H::MAX_PARAMS &&
              core::kMaxParamRefs == H::MAX_PARAM_REFS && core::kMaxGates == H::MAX_GATES);
static_assert(core::kMaxNodeParams == H::MAX_NODE_PARAMS &&
              core::kMaxNodeGates == H::MAX_NODE_GATES);
static_assert(core::ShortName::kMaxLength == static_cast<std::size_t>(H::MAX_NAME));
static_assert(core::Bit(core::DataSource::kPosition) == H::DATA_POSITION);
static_assert(core::Bit(core::DataSource::kOdometry) == H::DATA_ODOMETRY);
static_assert(core::Bit(core::DataSource::kSonar) == H::DATA_SONAR);
static_assert(core::Bit(core::DataSource::kLaser) == H::DATA_LASER);
static_assert(core::Bit(core::DataSource::kBlobfinder) == H::DATA_BLOBFINDER);
static_assert(core::Bit(core::DataSource::kGripper) == H::DATA_GRIPPER);
static_assert(core::Bit(core::DataSource::kBumpers) == H::DATA_BUMPERS);
static_assert(core::Bit(core::DataSource::kPoseEstimate) == H::DATA_POSE_ESTIMATE);
static_assert(core::Bit(core::DataSource::kMap) == H::DATA_MAP);
static_assert(core::kDataSourceCount == 9, "a new data source needs its DATA_* constant");
static_assert(limits::kDataMaskBits == static_cast<std::int32_t>(core::kAllData),
              "the input check's data bits must be the vocabulary's");
static_assert(core::Bit(core::Control::kVelocity) == H::CONTROL_VELOCITY);
static_assert(core::Bit(core::Control::kRotationVelocity) == H::CONTROL_ROTATION_VELOCITY);
static_assert(core::Bit(core::Control::kGripper) == H::CONTROL_GRIPPER);
static_assert(core::Bit(core::Control::kCamera) == H::CONTROL_CAMERA);
static_assert(core::kControlCount == 4, "a new control needs its CONTROL_* constant");
static_assert(static_cast<int>(core::NodeKind::kArbiter) == dbhg::ubf_node_t::KIND_ARBITER);
static_assert(static_cast<int>(core::NodeKind::kBehavior) == dbhg::ubf_node_t::KIND_BEHAVIOR);

// --- writing: big-endian, as LCM ---

class Writer {
 public:
  Writer(std::uint8_t* buffer, std::size_t capacity) : p_(buffer), end_(buffer + capacity) {}
  bool ok() const { return ok_; }
  std::size_t written(const std::uint8_t* start) const {
    return static_cast<std::size_t>(p_ - start);
  }

  void U(std::uint64_t v, int bytes) {
    if (!ok_ || end_ - p_ < bytes) {
      ok_ = false;
      return;
    }
    for (int i = bytes - 1; i >= 0; --i) *p_++ = static_cast<std::uint8_t>(v >> (8 * i));
  }
  void I8(int v) { U(static_cast<std::uint8_t>(v), 1); }
  void I16(int v) { U(static_cast<std::uint16_t>(v), 2); }
  void I32(std::int32_t v) { U(static_cast<std::uint32_t>(v), 4); }
  void I64(std::int64_t v) { U(static_cast<std::uint64_t>(v), 8); }
  void Bool(bool v) { I8(v ? 1 : 0); }
  void F32(float v) {
    std::uint32_t bits = 0;
    std::memcpy(&bits, &v, sizeof(bits));
    U(bits, 4);
  }
  void F64(double v) {
    std::uint64_t bits = 0;
    std::memcpy(&bits, &v, sizeof(bits));
    U(bits, 8);
  }
  void Name(const core::ShortName& name) {
    I8(static_cast<int>(name.size()));
    if (!ok_ || end_ - p_ < static_cast<std::ptrdiff_t>(name.size())) {
      ok_ = false;
      return;
    }
    std::memcpy(p_, name.c_str(), name.size());
    p_ += name.size();
  }

 private:
  std::uint8_t* p_;
  std::uint8_t* end_;
  bool ok_ = true;
};

// The hierarchy's distinct parameters, in first-use order (nodes, then conditions).
class ParamTable {
 public:
  /// @return the entry's index, or -1 when the table is full.
  int Index(const core::Param& p) {
    for (int i = 0; i < size_; ++i) {
      if (core::SameParam(*items_[static_cast<std::size_t>(i)], p)) return i;
    }
    if (size_ >= core::kMaxDistinctParams) return -1;
    items_[static_cast<std::size_t>(size_)] = &p;
    return size_++;
  }
  int size() const { return size_; }
  const core::Param& operator[](int i) const { return *items_[static_cast<std::size_t>(i)]; }

 private:
  std::array<const core::Param*, core::kMaxDistinctParams> items_{};
  int size_ = 0;
};

void WriteRefs(const core::Params& params, ParamTable* table, Writer* w) {
  w->I16(params.size());
  for (int i = 0; i < params.size(); ++i) w->I16(table->Index(params[i]));
}

}  // namespace

std::size_t EncodeHierarchy(const HierarchyEnvelope& envelope, const core::HierarchyDescription& d,
                            std::uint8_t* buffer, std::size_t capacity,
                            const char** error) noexcept {
  // Totals first: they bound the size (kMaxHierarchyBytes), the per-node limits do not.
  if (const char* why = core::CheckWireTotals(d)) {
    *error = why;
    return 0;
  }
  ParamTable table;
  for (const core::NodeDescription& n : d.nodes) {
    for (int i = 0; i < n.params.size(); ++i) table.Index(n.params[i]);
  }
  for (const core::ConditionDescription& c : d.conditions) {
    for (int i = 0; i < c.params.size(); ++i) table.Index(c.params[i]);
  }

  Writer w(buffer, capacity);
  w.I64(H::getHash());
  w.I64(envelope.utime);
  w.I64(envelope.seq);
  w.I64(envelope.frame);
  w.I64(d.id);
  w.Bool(envelope.clear);
  w.Name(d.name);
  w.I32(static_cast<std::int32_t>(d.data_mask));
  w.I64(static_cast<std::int64_t>(d.seed));
  w.I16(table.size());
  for (int i = 0; i < table.size(); ++i) {
    const core::Param& p = table[i];
    w.Name(p.name);
    w.Bool(p.is_text);
    w.F64(p.is_text ? 0.0 : p.value);
    w.Name(p.is_text ? p.text : core::ShortName());
  }
  w.I16(static_cast<int>(d.nodes.size()));
  for (const core::NodeDescription& n : d.nodes) {
    w.I8(static_cast<int>(n.kind));
    w.I16(n.parent);
    w.Name(n.type);
    w.Name(n.name);
    w.I32(n.rank);
    w.I16(n.seq);
    w.F32(static_cast<float>(n.vote_min));
    w.F32(static_cast<float>(n.vote_max));
    w.I8(n.controls);
    WriteRefs(n.params, &table, &w);
    w.I16(static_cast<int>(n.gates.size()));
    for (const core::GateTerm& g : n.gates) {
      w.I16(g.condition);
      w.Bool(g.value);
    }
  }
  w.I16(static_cast<int>(d.conditions.size()));
  for (const core::ConditionDescription& c : d.conditions) {
    w.Name(c.name);
    WriteRefs(c.params, &table, &w);
  }
  if (!w.ok()) {
    *error = "the encoded hierarchy does not fit the buffer";
    return 0;
  }
  return w.written(buffer);
}

std::vector<std::uint8_t> EncodeHierarchy(const HierarchyEnvelope& envelope,
                                          const core::HierarchyDescription& desc,
                                          std::string* error) {
  std::vector<std::uint8_t> bytes(kMaxHierarchyBytes);
  const char* why = nullptr;
  const std::size_t n = EncodeHierarchy(envelope, desc, bytes.data(), bytes.size(), &why);
  if (n == 0) {
    *error = why;
    return {};
  }
  bytes.resize(n);
  return bytes;
}

namespace {

// --- reading ---

class Reader {
 public:
  Reader(const void* data, std::size_t size)
      : p_(static_cast<const std::uint8_t*>(data)), end_(p_ + size) {}
  bool ok() const { return ok_; }
  bool at_end() const { return p_ == end_; }

  std::uint64_t U(int bytes) {
    if (!ok_ || end_ - p_ < bytes) {
      ok_ = false;
      return 0;
    }
    std::uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) v = (v << 8U) | *p_++;
    return v;
  }
  int I8() { return static_cast<std::int8_t>(U(1)); }
  int I16() { return static_cast<std::int16_t>(U(2)); }
  std::int32_t I32() { return static_cast<std::int32_t>(U(4)); }
  std::int64_t I64() { return static_cast<std::int64_t>(U(8)); }
  bool Bool() { return U(1) != 0; }
  float F32() {
    const auto bits = static_cast<std::uint32_t>(U(4));
    float v = 0.0F;
    std::memcpy(&v, &bits, sizeof(v));
    return v;
  }
  double F64() {
    const std::uint64_t bits = U(8);
    double v = 0.0;
    std::memcpy(&v, &bits, sizeof(v));
    return v;
  }
  /// A length-prefixed name. Sets `*too_long` when it has more than 31 bytes or a NUL.
  void Name(core::ShortName* out, bool* bad) {
    const int n = I8();
    if (!ok_) return;
    if (n < 0 || static_cast<std::size_t>(n) > core::ShortName::kMaxLength) {
      // Well-formed LCM (a negative count is not, for lcm-gen's decoders), but too long for us:
      // skip the bytes so that the caller can report it.
      *bad = true;
      if (n > 0) Skip(n);
      if (n < 0) ok_ = false;
      return;
    }
    if (end_ - p_ < n) {
      ok_ = false;
      return;
    }
    const char* s = reinterpret_cast<const char*>(p_);
    if (std::memchr(s, 0, static_cast<std::size_t>(n)) != nullptr) *bad = true;
    out->Assign(std::string_view(s, static_cast<std::size_t>(n)));
    p_ += n;
  }
  void Skip(int n) {
    if (end_ - p_ < n) {
      ok_ = false;
      return;
    }
    p_ += n;
  }

 private:
  const std::uint8_t* p_;
  const std::uint8_t* end_;
  bool ok_ = true;
};

// Result of one step: keep going, the bytes ran out (undecodable), or rejected (error set).
enum class Step : std::uint8_t { kGo, kTruncated, kRejected };

Step Count(Reader* r, int capacity, const char* what, int* out, BuildError* error) {
  *out = r->I16();
  if (!r->ok()) return Step::kTruncated;
  if (*out < 0 || *out > capacity) {
    error->Set(RejectReason::kCapacity, "%s %d outside 0..%d", what, *out, capacity);
    return Step::kRejected;
  }
  return Step::kGo;
}

Step ReadRefs(Reader* r, const std::array<core::Param, core::kMaxDistinctParams>& table,
              int table_size, const char* owner, int index, int* refs_left, core::Params* out,
              BuildError* error) {
  out->Clear();
  int count = 0;
  const Step s = Count(r, core::kMaxNodeParams, "param_count", &count, error);
  if (s != Step::kGo) return s;
  *refs_left -= count;
  if (*refs_left < 0) {
    error->Set(RejectReason::kCapacity, "more than %d parameter references", core::kMaxParamRefs);
    return Step::kRejected;
  }
  for (int i = 0; i < count; ++i) {
    const int k = r->I16();
    if (!r->ok()) return Step::kTruncated;
    if (k < 0 || k >= table_size) {
      error->Set(RejectReason::kParameter, "%s %d: parameter index %d of %d", owner, index, k,
                 table_size);
      return Step::kRejected;
    }
    const core::Param& p = table[static_cast<std::size_t>(k)];
    const bool added = p.is_text ? out->AddText(p.name.view(), p.text.view())
                                 : out->AddNumber(p.name.view(), p.value);
    if (!added) {
      error->Set(RejectReason::kParameter, "%s %d: parameter '%s' given twice", owner, index,
                 p.name.c_str());
      return Step::kRejected;
    }
  }
  return Step::kGo;
}

Step Decode(Reader* r, HierarchyEnvelope* env, core::HierarchyDescription* d, BuildError* error) {
  if (static_cast<std::int64_t>(r->U(8)) != H::getHash() || !r->ok()) return Step::kTruncated;
  env->utime = r->I64();
  env->seq = r->I64();
  env->frame = r->I64();
  d->id = r->I64();
  env->clear = r->Bool();
  bool bad_name = false;
  r->Name(&d->name, &bad_name);
  d->data_mask = static_cast<core::DataMask>(r->I32());
  d->seed = static_cast<std::uint64_t>(r->I64());
  if (!r->ok()) return Step::kTruncated;
  if (bad_name) {
    error->Set(RejectReason::kName, "hierarchy name longer than 31 bytes or with a NUL");
    return Step::kRejected;
  }

  std::array<core::Param, core::kMaxDistinctParams> table;
  int table_size = 0;
  Step s = Count(r, core::kMaxDistinctParams, "param_count", &table_size, error);
  if (s != Step::kGo) return s;
  for (int i = 0; i < table_size; ++i) {
    core::Param& p = table[static_cast<std::size_t>(i)];
    r->Name(&p.name, &bad_name);
    p.is_text = r->Bool();
    p.value = r->F64();
    r->Name(&p.text, &bad_name);
    if (!r->ok()) return Step::kTruncated;
    if (bad_name || p.name.empty()) {
      error->Set(RejectReason::kName,
                 "parameter %d: name empty, or a name or text longer than "
                 "31 bytes or with a NUL",
                 i);
      return Step::kRejected;
    }
  }

  int refs_left = core::kMaxParamRefs;
  int gates_left = core::kMaxGates;
  int node_count = 0;
  s = Count(r, core::kMaxNodes, "node_count", &node_count, error);
  if (s != Step::kGo) return s;
  for (int i = 0; i < node_count; ++i) {
    core::NodeDescription* n = d->nodes.emplace();
    const int kind = r->I8();
    n->parent = r->I16();
    r->Name(&n->type, &bad_name);
    r->Name(&n->name, &bad_name);
    n->rank = r->I32();
    n->seq = r->I16();
    n->vote_min = static_cast<double>(r->F32());
    n->vote_max = static_cast<double>(r->F32());
    n->controls = static_cast<std::uint8_t>(r->I8());
    if (!r->ok()) return Step::kTruncated;
    if (bad_name) {
      error->Set(RejectReason::kName, "node %d: type or name longer than 31 bytes or with a NUL",
                 i);
      return Step::kRejected;
    }
    if (kind != dbhg::ubf_node_t::KIND_ARBITER && kind != dbhg::ubf_node_t::KIND_BEHAVIOR) {
      error->Set(RejectReason::kShape, "node %d: kind %d is neither arbiter (0) nor behavior (1)",
                 i, kind);
      return Step::kRejected;
    }
    n->kind = static_cast<core::NodeKind>(kind);
    s = ReadRefs(r, table, table_size, "node", i, &refs_left, &n->params, error);
    if (s != Step::kGo) return s;
    int gate_count = 0;
    s = Count(r, core::kMaxNodeGates, "gate_count", &gate_count, error);
    if (s != Step::kGo) return s;
    gates_left -= gate_count;
    if (gates_left < 0) {
      error->Set(RejectReason::kCapacity, "more than %d gate terms", core::kMaxGates);
      return Step::kRejected;
    }
    for (int g = 0; g < gate_count; ++g) {
      const int condition = r->I16();
      const bool value = r->Bool();
      n->gates.push(core::GateTerm{static_cast<std::int16_t>(condition), value});
    }
    if (!r->ok()) return Step::kTruncated;
  }
  int condition_count = 0;
  s = Count(r, core::kMaxConditions, "condition_count", &condition_count, error);
  if (s != Step::kGo) return s;
  for (int i = 0; i < condition_count; ++i) {
    core::ConditionDescription* c = d->conditions.emplace();
    r->Name(&c->name, &bad_name);
    if (!r->ok()) return Step::kTruncated;
    if (bad_name) {
      error->Set(RejectReason::kName, "condition %d: name longer than 31 bytes or with a NUL", i);
      return Step::kRejected;
    }
    s = ReadRefs(r, table, table_size, "condition", i, &refs_left, &c->params, error);
    if (s != Step::kGo) return s;
  }
  return r->at_end() ? Step::kGo : Step::kTruncated;
}

}  // namespace

DecodeStatus DecodeHierarchy(const void* data, std::size_t size, HierarchyEnvelope* envelope,
                             core::HierarchyDescription* desc, BuildError* error) noexcept {
  error->Clear();
  desc->Clear();
  *envelope = HierarchyEnvelope{};
  Reader r(data, size);
  switch (Decode(&r, envelope, desc, error)) {
    case Step::kGo:
      return DecodeStatus::kOk;
    case Step::kRejected:
      return DecodeStatus::kRejected;
    case Step::kTruncated:
      break;
  }
  return DecodeStatus::kUndecodable;
}

// --- subscriber ---

HierarchySubscriber::HierarchySubscriber(Bus* bus, const char* channel, OnMessage on_message,
                                         OnReject on_reject)
    : bus_(bus),
      channel_name_(channel),
      on_message_(std::move(on_message)),
      on_reject_(std::move(on_reject)),
      desc_(std::make_unique<core::HierarchyDescription>()),
      rejects_(channel) {
  subscription_ = bus->Subscribe(channel, &HierarchySubscriber::Dispatch, this);
  if (subscription_ == nullptr)
    throw std::runtime_error(std::string("cannot subscribe to ") + channel);
  lcm_subscription_set_queue_capacity(subscription_, kQueueCapacity);  // as bus::Subscriber
}

HierarchySubscriber::~HierarchySubscriber() { bus_->Unsubscribe(subscription_); }

void HierarchySubscriber::Dispatch(const lcm_recv_buf_t* rbuf, const char* /*channel*/,
                                   void* self) {
  static_cast<HierarchySubscriber*>(self)->Deliver(rbuf->data, rbuf->data_size);
}

void HierarchySubscriber::Deliver(const void* data, std::size_t size) noexcept {
  if (verifier_ != nullptr &&
      verifier_->Verify(channel_name_, data, &size) != auth::Verdict::kAccepted) {
    return;
  }
  Receive(data, size);
}

void HierarchySubscriber::Receive(const void* data, std::size_t size) noexcept {
  ++counters_.received;
  try {
    const HierarchyVerdict v = CheckHierarchyInput(data, size, &envelope_, desc_.get(), &error_);
    const char* reason = v.reason;
    if (reason == kReasonUndecodable) {
      ++counters_.undecodable;
      rejects_.Count(reason, clocks_.monotonic_us());
      return;
    }
    if (reason == nullptr) reason = stamps_.Admit(envelope_.utime, clocks_.realtime_us());
    if (reason != nullptr) {
      ++counters_.rejected;
      rejects_.Count(reason, clocks_.monotonic_us());
      if (v.decoder_rejected && on_reject_) on_reject_(desc_->id, error_);
      return;
    }
    ++counters_.accepted;
    if (on_message_) on_message_(envelope_, *desc_);
  } catch (...) {
    ++counters_.errors;
    rejects_.Count(kReasonException, clocks_.monotonic_us());
  }
}

}  // namespace dbhg::bus
