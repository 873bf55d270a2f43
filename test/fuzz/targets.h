#pragma once

// Fuzz targets (docs/RELIABILITY.md): one per LCM type a process receives (decode, the bus's
// meaning checks, then the receiving process's own conversion and state) and one per file loader
// (behavior library, OP plan, world, executive script). Each is a plain function, so the same
// code runs under libFuzzer (libfuzzer_main.cc, clang only) and, in every build, replays the seed
// corpora and the kept crash inputs under ctest (replay_main.cc).

#include <cstddef>
#include <cstdint>

namespace dbhg::fuzz {

using TargetFn = int (*)(const std::uint8_t* data, std::size_t size);

struct Target {
  const char* name;  ///< "lcm_odometry_t", "library", ...
  TargetFn run;
};

/// Every target, ending with {nullptr, nullptr}.
const Target* Targets() noexcept;
/// The target named `name`, or nullptr.
const Target* FindTarget(const char* name) noexcept;

// Defined in targets_lcm.cc and targets_files.cc.
int FuzzOdometry(const std::uint8_t* d, std::size_t n);
int FuzzSonar(const std::uint8_t* d, std::size_t n);
int FuzzLaser(const std::uint8_t* d, std::size_t n);
int FuzzBlobs(const std::uint8_t* d, std::size_t n);
int FuzzGripper(const std::uint8_t* d, std::size_t n);
int FuzzBumpers(const std::uint8_t* d, std::size_t n);
int FuzzFrame(const std::uint8_t* d, std::size_t n);
int FuzzCmd(const std::uint8_t* d, std::size_t n);
int FuzzDeviceCmd(const std::uint8_t* d, std::size_t n);
int FuzzPower(const std::uint8_t* d, std::size_t n);
int FuzzTruth(const std::uint8_t* d, std::size_t n);
int FuzzHierarchy(const std::uint8_t* d, std::size_t n);
int FuzzChunk(const std::uint8_t* d, std::size_t n);
int FuzzUbfStatus(const std::uint8_t* d, std::size_t n);
int FuzzOp(const std::uint8_t* d, std::size_t n);
int FuzzDbhgStatus(const std::uint8_t* d, std::size_t n);
int FuzzLibrary(const std::uint8_t* d, std::size_t n);
int FuzzOpPlan(const std::uint8_t* d, std::size_t n);
int FuzzWorld(const std::uint8_t* d, std::size_t n);
int FuzzScript(const std::uint8_t* d, std::size_t n);

/// Aborts with `what` on stderr: a broken property is a crash libFuzzer keeps.
[[noreturn]] void Fail(const char* what) noexcept;

}  // namespace dbhg::fuzz
