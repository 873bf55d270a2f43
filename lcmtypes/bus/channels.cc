#include "lcmtypes/bus/channels.h"

#include <cstdio>
#include <cstdlib>

namespace dbhg::bus {

namespace internal {
char g_robot_names[kChannelCount][kMaxChannelName + 1] = {};
bool g_robot_set = false;
}  // namespace internal

namespace {
char g_robot[kMaxRobotName + 1] = {};
}  // namespace

bool ValidRobotName(std::string_view robot, std::string* error) {
  auto fail = [error](const std::string& why) {
    if (error != nullptr) *error = why;
    return false;
  };
  if (robot.empty()) return fail("a robot name is 1 to 4 characters; this one is empty");
  if (robot.size() > kMaxRobotName) {
    return fail("a robot name is at most " + std::to_string(kMaxRobotName) +
                " characters (its channels, ROBOT/SHORT, must stay within " +
                std::to_string(kMaxChannelName) + ", DESIGN.md section 2); this one has " +
                std::to_string(robot.size()));
  }
  if (robot[0] < 'a' || robot[0] > 'z') return fail("a robot name starts with a lowercase letter");
  for (char c : robot) {
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9'))) {
      return fail(std::string("a robot name holds only lowercase letters and digits, not '") + c +
                  "'");
    }
  }
  return true;
}

bool SetRobot(std::string_view robot, std::string* error) {
  if (!ValidRobotName(robot, error)) return false;
  if (internal::g_robot_set) {
    if (robot == g_robot) return true;
    if (error != nullptr) *error = std::string("the robot is already '") + g_robot + "'";
    return false;
  }
  robot.copy(g_robot, robot.size());
  g_robot[robot.size()] = '\0';
  for (const Channel* c : kAllChannels) {
    std::snprintf(internal::g_robot_names[c->index()], kMaxChannelName + 1, "%s/%s", g_robot,
                  c->short_name());
  }
  internal::g_robot_set = true;
  return true;
}

const char* Robot() { return g_robot; }

std::string AllChannelsPattern() {
  return internal::g_robot_set ? std::string(g_robot) + "/.*" : std::string(".*");
}

void TakeRobotOption(int* argc, char** argv, const char* program) {
  int out = 1;
  for (int i = 1; i < *argc; ++i) {
    const std::string_view arg = argv[i];
    const char* value = nullptr;
    if (arg == "--") {  // the rest belongs to the process
      while (i < *argc) argv[out++] = argv[i++];
      break;
    }
    if (arg == "--robot") {
      if (i + 1 >= *argc) {
        std::fprintf(stderr, "%s: --robot needs a value (see --help)\n", program);
        std::exit(2);
      }
      value = argv[++i];
    } else if (arg.substr(0, 8) == "--robot=") {
      value = argv[i] + 8;
    } else {
      argv[out++] = argv[i];
      continue;
    }
    std::string error;
    if (!SetRobot(value, &error)) {
      std::fprintf(stderr, "%s: --robot '%s': %s\n", program, value, error.c_str());
      std::exit(2);
    }
  }
  argv[out] = nullptr;
  *argc = out;
}

}  // namespace dbhg::bus
