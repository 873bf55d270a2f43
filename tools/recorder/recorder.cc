// dbhg_recorder: records a run of the stack from the bus for experiments, the demo and the
// stack benchmark. Writes CSV files and a summary.json into --out, and can end the run when a
// condition is met (sim time, deliveries, an OP completing).
//
// It reads SIM_TRUTH, which the controller and sequencer never do: ground truth is for tools.

#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "common/cli.h"
#include "common/json.h"
#include "lcmtypes/bus/bus.h"
#include "lcmtypes/bus/chunks.h"
#include "lcmtypes/bus/lcm_log.h"
#include "lcmtypes/bus/lockstep.h"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void OnSignal(int) { g_stop = 1; }

struct Options {
  std::string url = dbhg::bus::kDefaultLcmUrl;
  std::string out;
  double until_sim_s = -1.0;
  int until_delivered = -1;
  std::string until_op;     // stop when an OP of this name completes (or, with --until-all, all)
  int until_ops_done = -1;  // stop when this many OPs ended (complete or failed)
  double wall_timeout_s = 600.0;
  double stuck_s = 30.0;   // no progress for this long counts as stuck
  bool realtime = false;   // stamps are CLOCK_REALTIME: times count from the first message
  bool lockstep = false;   // take part in the lockstep as `recorder`
  std::string bus_log;     // every message of every channel, lcm-logger format
  std::string until_left;  // stop when this lockstep participant has left
};

constexpr char kAbout[] =
    "usage: dbhg_recorder --out DIR [--lcm-url URL] [--until-sim-s T] [--until-delivered N]\n"
    "                     [--until-op NAME] [--until-ops-done N] [--wall-timeout-s S]\n"
    "                     [--stuck-s S] [--realtime] [--lockstep] [--bus-log FILE]\n"
    "                     [--until-left PARTICIPANT] [--robot NAME]\n"
    "Records SIM_TRUTH, P2AT_ODOMETRY, P2AT_POWER, UBF_HIERARCHY, UBF_STATUS and DBHG_STATUS\n"
    "into DIR/trajectory.csv, power.csv, switches.csv, ops.csv and DIR/summary.json.\n"
    "Ends on SIGINT/SIGTERM, or when a --until condition holds (exit 0), or after\n"
    "--wall-timeout-s of wall time (exit 3). Times are the messages' stamps: sim time in\n"
    "lockstep; with --realtime (stamps from the wall clock) they count from the first\n"
    "message received.";

const char* ItemStatusName(int s) {
  switch (s) {
    case dbhg::dbhg_item_t::QUEUED:
      return "queued";
    case dbhg::dbhg_item_t::PLANNED:
      return "planned";
    case dbhg::dbhg_item_t::PLAN_FAILED:
      return "plan_failed";
    case dbhg::dbhg_item_t::DISPATCHED:
      return "dispatched";
    case dbhg::dbhg_item_t::RUNNING:
      return "running";
    case dbhg::dbhg_item_t::COMPLETE:
      return "complete";
    case dbhg::dbhg_item_t::FAILED:
      return "failed";
    case dbhg::dbhg_item_t::CANCELLED:
      return "cancelled";
    default:
      return "unknown";
  }
}

const char* kDeviceNames[] = {"encoders", "sonar",   "laser",  "camera",
                              "gripper",  "bumpers", "motors", "controller_pc"};

struct OpRecord {
  std::int64_t op_id = 0;
  std::string name;
  std::string status;
  std::string behaviors;
  double first_seen_s = -1;
  double ended_s = -1;
};

class Recorder {
 public:
  Recorder(const Options& o, dbhg::bus::Bus* bus)
      : o_(o),
        truth_(
            bus, dbhg::bus::kChannelTruth,
            [this](const dbhg::truth_t& m) {
              Seen(dbhg::frame_t::HAS_TRUTH, m.header);
              OnTruth(m);
            },
            [this](const auto& m, const char*) { Seen(dbhg::frame_t::HAS_TRUTH, m.header); }),
        odom_(
            bus, dbhg::bus::kChannelOdometry,
            [this](const dbhg::odometry_t& m) {
              Seen(dbhg::frame_t::HAS_ODOMETRY, m.header);
              odom_last_ = m;
              have_odom_ = true;
            },
            [this](const auto& m, const char*) { Seen(dbhg::frame_t::HAS_ODOMETRY, m.header); }),
        power_(
            bus, dbhg::bus::kChannelPower,
            [this](const dbhg::power_t& m) {
              Seen(dbhg::frame_t::HAS_POWER, m.header);
              OnPower(m);
            },
            [this](const auto& m, const char*) { Seen(dbhg::frame_t::HAS_POWER, m.header); }),
        hierarchy_(bus, dbhg::bus::kChannelHierarchy,
                   [this](const dbhg::ubf_hierarchy_t& m) { OnHierarchy(m); }),
        // A hierarchy larger than one fragment arrives in UBF_CHUNKs: its node names all the same.
        chunks_(bus, dbhg::bus::kChannelHierarchyChunk,
                [this](const std::uint8_t* data, std::size_t size) {
                  hierarchy_.Deliver(data, size);
                  return true;
                }),
        status_(bus, dbhg::bus::kChannelUbfStatus,
                [this](const dbhg::ubf_status_t& m) { OnStatus(m); }),
        dbhg_(bus, dbhg::bus::kChannelDbhgStatus,
              [this](const dbhg::dbhg_status_t& m) { OnDbhg(m); }) {
    // A republished frame repeats the simulator's messages: each is recorded once.
    truth_.DropRepeats();
    odom_.DropRepeats();
    power_.DropRepeats();
    trajectory_.open(o.out + "/trajectory.csv");
    trajectory_
        << "t_s,truth_x_m,truth_y_m,truth_theta_rad,odom_x_m,odom_y_m,odom_theta_rad,"
           "charge_pct,delivered,stuck,collisions,path_length_m,est_x_m,est_y_m,est_theta_rad\n";
    power_csv_.open(o.out + "/power.csv");
    power_csv_ << "t_s,charge_pct,draw_w";
    for (const char* d : kDeviceNames) power_csv_ << "," << d;
    power_csv_ << "\n";
    switches_.open(o.out + "/switches.csv");
    switches_ << "t_s,hierarchy_id,control,from,to\n";
    ops_csv_.open(o.out + "/ops.csv");
    ops_csv_ << "t_s,op_id,name,status,hierarchy_id,behaviors\n";
  }

  bool Done() const { return done_; }
  /// Lockstep: the participant that must hear of every simulator message the recorder needs.
  void SetLockstep(dbhg::bus::LockstepParticipant* p) {
    lockstep_ = p;
    p->Require(dbhg::frame_t::HAS_TRUTH);
    p->Require(dbhg::frame_t::HAS_ODOMETRY);
    p->Require(dbhg::frame_t::HAS_POWER);
  }
  void Finish(const char* why) {
    if (!done_) ended_by_ = why;
    done_ = true;
  }

  void WriteSummary(const char* ended_by) {
    using dbhg::json::Json;
    const auto pose = [](double x, double y, double theta) -> Json {
      return {{"x_m", x}, {"y_m", y}, {"theta_rad", theta}};
    };
    Json summary = {{"ended_by", ended_by},
                    {"sim_time_s", sim_s_},
                    {"truth", pose(truth_last_.x_m, truth_last_.y_m, truth_last_.theta_rad)},
                    {"odometry", pose(odom_last_.x_m, odom_last_.y_m, odom_last_.theta_rad)},
                    {"odometry_error_m", truth_last_.odometry_error_m}};
    if (have_status_) {
      summary["estimate"] =
          pose(status_last_.pose_x_m, status_last_.pose_y_m, status_last_.pose_theta_rad);
      summary["estimate_error_m"] = std::hypot(status_last_.pose_x_m - truth_last_.x_m,
                                               status_last_.pose_y_m - truth_last_.y_m);
      summary["scan_matches"] = status_last_.scan_matches;
      summary["scan_rejects"] = status_last_.scan_rejects;
    }
    summary["path_length_m"] = truth_last_.path_length_m;
    summary["charge_pct"] = truth_last_.charge_pct;
    summary["measured_charge_pct"] = power_last_.charge_pct;
    summary["delivered"] = truth_last_.delivered;
    summary["collisions"] = truth_last_.collisions;
    summary["stuck_events"] = stuck_events_;
    summary["longest_stuck_s"] = longest_stuck_s_;
    summary["behavior_switches"] = switch_count_;
    summary["hierarchies"] = hierarchy_names_.size();
    Json ops = Json::array();
    for (const auto& [id, op] : ops_) {
      ops.push_back({{"op_id", op.op_id},
                     {"name", op.name},
                     {"status", op.status},
                     {"first_seen_s", op.first_seen_s},
                     {"ended_s", op.ended_s},
                     {"behaviors", op.behaviors}});
    }
    summary["ops"] = std::move(ops);
    // Indented, one field a line: people read it, and shell checks grep '"delivered": 1,'.
    std::ofstream(o_.out + "/summary.json") << dbhg::json::Dump(summary, 2) << "\n";
  }

 private:
  // A stamp in seconds of the run: sim time as it is in lockstep; in real time, from the first
  // message (the stamps are the wall clock's).
  double Seconds(std::int64_t utime) {
    // utime / 1e6 is the double nearest the decimal seconds (summary.json prints it shortest).
    if (!o_.realtime) return static_cast<double>(utime) / 1e6;
    if (t0_us_ < 0) t0_us_ = utime;
    return static_cast<double>(utime - t0_us_) / 1e6;
  }

  void OnTruth(const dbhg::truth_t& m) {
    // Lockstep: frame 0 is the roll call; a recorder that joined while it was being published
    // may have heard only part of it (its odometry, say), so its rows start at frame 1.
    if (RollCall(m.header)) return;
    truth_last_ = m;
    sim_s_ = Seconds(m.header.utime);
    trajectory_ << sim_s_ << "," << m.x_m << "," << m.y_m << "," << m.theta_rad << ",";
    if (have_odom_) {
      trajectory_ << odom_last_.x_m << "," << odom_last_.y_m << "," << odom_last_.theta_rad;
    } else {
      trajectory_ << ",,";
    }
    trajectory_ << "," << m.charge_pct << "," << m.delivered << "," << (m.stuck ? 1 : 0) << ","
                << m.collisions << "," << m.path_length_m << ",";
    // The controller's estimate (odometry corrected by the laser), from its last status.
    if (have_status_) {
      trajectory_ << status_last_.pose_x_m << "," << status_last_.pose_y_m << ","
                  << status_last_.pose_theta_rad << "\n";
    } else {
      trajectory_ << ",,\n";
    }
    if (m.stuck) {
      if (stuck_since_s_ < 0) {
        stuck_since_s_ = sim_s_;
        ++stuck_events_;
      }
      longest_stuck_s_ = std::max(longest_stuck_s_, sim_s_ - stuck_since_s_);
    } else {
      stuck_since_s_ = -1;
    }
    if (o_.until_sim_s > 0 && sim_s_ >= o_.until_sim_s) Finish("sim_time");
    if (o_.until_delivered > 0 && m.delivered >= o_.until_delivered) Finish("delivered");
  }

  void OnPower(const dbhg::power_t& m) {
    if (RollCall(m.header)) return;
    power_last_ = m;
    const double t = Seconds(m.header.utime);
    power_csv_ << t << "," << m.charge_pct << "," << m.draw_w;
    std::string states[dbhg::device_t::COUNT];
    for (int i = 0; i < m.count; ++i) {
      static const char* kStates[] = {"off", "on", "publishing", "failed"};
      if (m.device[i] >= 0 && m.device[i] < dbhg::device_t::COUNT)
        states[m.device[i]] = kStates[m.state[i]];
    }
    for (const auto& st : states) power_csv_ << "," << st;
    power_csv_ << "\n";
  }

  // Lockstep: what a participant sends while acting on the roll call (frame 0) is ignored; a
  // participant that joined late may not have heard it (docs/CONTRACTS.md).
  bool RollCall(const dbhg::header_t& h) const { return o_.lockstep && h.frame < 1; }
  void Seen(std::int32_t bit, const dbhg::header_t& h) {
    if (lockstep_ != nullptr) lockstep_->Seen(bit, h);
  }

  void OnHierarchy(const dbhg::ubf_hierarchy_t& m) {
    if (RollCall(m.header)) return;
    auto& names = hierarchy_names_[m.hierarchy_id];
    names.clear();
    for (int i = 0; i < m.node_count; ++i) names.emplace_back(dbhg::bus::GetName(m.nodes[i].name));
  }

  void OnStatus(const dbhg::ubf_status_t& m) {
    if (RollCall(m.header)) return;
    status_last_ = m;
    have_status_ = true;
    static const char* kControls[] = {"velocity", "rotation_velocity", "gripper", "camera"};
    const double t = Seconds(m.header.utime);
    // A behavior switch: the behavior winning the velocity changes within one hierarchy.
    for (int c = 0; c < 1; ++c) {
      const int w = m.winner[c];
      if (m.hierarchy_id == last_status_hierarchy_ && w != last_winner_[c] && w >= 0 &&
          last_winner_[c] >= 0) {
        ++switch_count_;
        switches_ << t << "," << m.hierarchy_id << "," << kControls[c] << ","
                  << NodeName(m.hierarchy_id, last_winner_[c]) << "," << NodeName(m.hierarchy_id, w)
                  << "\n";
      }
      if (w >= 0 || m.hierarchy_id != last_status_hierarchy_) last_winner_[c] = w;
    }
    last_status_hierarchy_ = m.hierarchy_id;
  }

  std::string NodeName(std::int64_t id, int node) const {
    auto it = hierarchy_names_.find(id);
    if (it == hierarchy_names_.end() || node < 0 || node >= static_cast<int>(it->second.size())) {
      return "node" + std::to_string(node);
    }
    return it->second[static_cast<std::size_t>(node)];
  }

  void OnDbhg(const dbhg::dbhg_status_t& m) {
    if (RollCall(m.header)) return;
    const double t = sim_s_;
    int ended = 0;
    for (const auto& item : m.items) {
      OpRecord& op = ops_[item.op_id];
      const std::string status = ItemStatusName(item.status);
      std::string behaviors;
      for (const auto& b : item.behaviors) behaviors += (behaviors.empty() ? "" : ";") + b;
      if (op.first_seen_s < 0) op.first_seen_s = t;
      if (op.status != status || op.behaviors != behaviors) {
        ops_csv_ << t << "," << item.op_id << "," << item.name << "," << status << ","
                 << item.hierarchy_id << "," << behaviors << "\n";
        ops_csv_.flush();
      }
      const bool is_end = status == "complete" || status == "failed" || status == "plan_failed" ||
                          status == "cancelled";
      if (is_end && op.ended_s < 0) op.ended_s = t;
      op.op_id = item.op_id;
      op.name = item.name;
      op.status = status;
      op.behaviors = behaviors;
      if (status == "complete" && !o_.until_op.empty() && item.name == o_.until_op)
        Finish("op_complete");
    }
    for (const auto& [id, op] : ops_) {
      if (op.ended_s >= 0) ++ended;
    }
    if (o_.until_ops_done > 0 && ended >= o_.until_ops_done) Finish("ops_done");
  }

 public:
  const char* ended_by() const { return ended_by_; }
  void Flush() {
    trajectory_.flush();
    power_csv_.flush();
    switches_.flush();
    ops_csv_.flush();
  }

 private:
  Options o_;
  dbhg::bus::LockstepParticipant* lockstep_ = nullptr;
  dbhg::bus::Subscriber<dbhg::truth_t> truth_;
  dbhg::bus::Subscriber<dbhg::odometry_t> odom_;
  dbhg::bus::Subscriber<dbhg::power_t> power_;
  dbhg::bus::Subscriber<dbhg::ubf_hierarchy_t> hierarchy_;
  dbhg::bus::ChunkSubscriber chunks_;
  dbhg::bus::Subscriber<dbhg::ubf_status_t> status_;
  dbhg::bus::Subscriber<dbhg::dbhg_status_t> dbhg_;
  std::ofstream trajectory_, power_csv_, switches_, ops_csv_;
  dbhg::truth_t truth_last_{};
  dbhg::odometry_t odom_last_{};
  dbhg::power_t power_last_{};
  bool have_odom_ = false;
  dbhg::ubf_status_t status_last_{};
  bool have_status_ = false;
  std::int64_t t0_us_ = -1;
  double sim_s_ = 0.0;
  double stuck_since_s_ = -1.0;
  double longest_stuck_s_ = 0.0;
  int stuck_events_ = 0;
  std::map<std::int64_t, std::vector<std::string>> hierarchy_names_;
  std::int64_t last_status_hierarchy_ = -1;
  int last_winner_[4] = {-1, -1, -1, -1};
  int switch_count_ = 0;
  std::map<std::int64_t, OpRecord> ops_;
  bool done_ = false;
  const char* ended_by_ = "signal";
};

}  // namespace

int main(int argc, char** argv) {
  dbhg::bus::TakeRobotOption(&argc, argv, "dbhg_recorder");  // --robot NAME (channels.h)
  Options o;
  dbhg::cli::Program program("dbhg_recorder", kAbout);
  CLI::App& app = program.app();
  const auto positive = dbhg::cli::Number(0.0, 1e12, /*lo_open=*/true);
  app.add_option("--out", o.out, "the output directory (required)");
  program.AddLcmUrl(&o.url);
  app.add_option("--until-sim-s", o.until_sim_s, "end at sim time T s")->check(positive);
  app.add_option("--until-delivered", o.until_delivered, "end after N targets delivered")
      ->check(dbhg::cli::Integer(1, 1'000'000'000));
  app.add_option("--until-op", o.until_op, "end when the OP NAME completes");
  app.add_option("--until-ops-done", o.until_ops_done, "end after N OPs done")
      ->check(dbhg::cli::Integer(1, 1'000'000'000));
  app.add_option("--wall-timeout-s", o.wall_timeout_s, "give up after S s of wall time (exit 3)")
      ->check(positive);
  app.add_option("--stuck-s", o.stuck_s, "the robot counts as stuck after S s without progress")
      ->check(positive);
  app.add_flag("--realtime", o.realtime, "stamps come from the wall clock");
  app.add_flag("--lockstep", o.lockstep,
               "take part in the simulator's lockstep as `recorder`: the run waits for it; it "
               "ends one frame after its end condition, so that every output of the last frame "
               "is recorded");
  app.add_option("--bus-log", o.bus_log,
                 "write every message of every channel to FILE (lcm-logger format, stamped with "
                 "the receive time)");
  app.add_option("--until-left", o.until_left,
                 "end when lockstep participant P has left (e.g. deliberator)");
  program.AddRobot();
  if (auto rc = program.Parse(argc, argv)) return *rc;
  if (o.out.empty()) program.Fail("--out DIR is required");
  std::string error;
  auto bus = dbhg::bus::Bus::Open(o.url, &error);
  if (bus == nullptr) program.Fail("--lcm-url: " + error);
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  Recorder rec(o, bus.get());

  // The whole bus, as lcm-logger would write it.
  dbhg::bus::LcmLogWriter bus_log;
  lcm_subscription_t* all = nullptr;
  if (!o.bus_log.empty()) {
    if (!bus_log.Open(o.bus_log)) {
      std::fprintf(stderr, "dbhg_recorder: --bus-log '%s': cannot create the file\n",
                   o.bus_log.c_str());
      return 2;
    }
    all = bus->Subscribe(
        dbhg::bus::AllChannelsPattern().c_str(),  // this robot's channels
        [](const lcm_recv_buf_t* rbuf, const char* channel, void* log) {
          static_cast<dbhg::bus::LcmLogWriter*>(log)->WriteRaw(channel, rbuf->data, rbuf->data_size,
                                                               rbuf->recv_utime);
        },
        &bus_log);
    lcm_subscription_set_queue_capacity(all, 0);  // unbounded: the log must miss nothing
  }
  std::unique_ptr<dbhg::bus::Subscriber<dbhg::ack_t>> acks;
  if (!o.until_left.empty()) {
    acks = std::make_unique<dbhg::bus::Subscriber<dbhg::ack_t>>(
        bus.get(), dbhg::bus::kChannelAck, [&](const dbhg::ack_t& a) {
          if (a.leaving && dbhg::bus::GetName(a.participant) == o.until_left)
            rec.Finish("participant_left");
        });
  }
  // Lockstep: the end condition seen at frame k, the recorder acts on k+1 (by then every output
  // of frame k has arrived) and leaves with that frame's acknowledgement.
  int finishing = 0;  // 0 running, 1 end seen, 2 leaving
  std::unique_ptr<dbhg::bus::LockstepParticipant> lockstep;
  if (o.lockstep) {
    lockstep = std::make_unique<dbhg::bus::LockstepParticipant>(
        bus.get(), "recorder", [&](const dbhg::frame_t&) {
          if (finishing == 1) {
            finishing = 2;
            lockstep->Leave();
          } else if (finishing == 0 && rec.Done()) {
            finishing = 1;
          }
        });
    rec.SetLockstep(lockstep.get());
  }
  // With --bus-log it keeps every channel.
  dbhg::bus::ConfigureReceive(bus.get(), "dbhg_recorder", dbhg::bus::ReceiveMode::kDirect);
  auto running = [&] { return o.lockstep ? !lockstep->left() : !rec.Done(); };
  timespec start{};
  clock_gettime(CLOCK_MONOTONIC, &start);
  int rc = 0;
  while (g_stop == 0 && running()) {
    bus->Handle(100);
    timespec now{};
    clock_gettime(CLOCK_MONOTONIC, &now);
    if (static_cast<double>(now.tv_sec - start.tv_sec) > o.wall_timeout_s) {
      rc = 3;
      break;
    }
  }
  bus->Unsubscribe(all);
  bus_log.Close();
  rec.Flush();
  rec.WriteSummary(rc == 3 ? "wall_timeout" : rec.ended_by());
  return rc;
}
