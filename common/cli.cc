#include "common/cli.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <memory>
#include <sstream>
#include <utility>

#include "lcmtypes/bus/channels.h"

namespace dbhg::cli {
namespace {

// Formats a bound without trailing zeros: 60 not 60.000000.
std::string Bound(double v) {
  char text[32];
  std::snprintf(text, sizeof(text), "%g", v);
  return text;
}

constexpr std::size_t kNameColumn = 30;
constexpr std::size_t kLineWidth = 100;

// CLI11's formatter, with option descriptions wrapped to the 100-column lines of the project.
class WrappingFormatter : public CLI::Formatter {
 public:
  std::string make_option_desc(const CLI::Option* option) const override {
    const std::string text = CLI::Formatter::make_option_desc(option);
    const std::size_t width = kLineWidth - kNameColumn;
    std::string out, word;
    std::size_t line = 0;
    std::istringstream words(text);
    while (words >> word) {
      if (line > 0 && line + 1 + word.size() > width) {
        out += '\n';
        line = 0;
      } else if (line > 0) {
        out += ' ';
        ++line;
      }
      out += word;
      line += word.size();
    }
    return out;
  }
};

}  // namespace

Program::Program(std::string name, std::string about)
    : name_(std::move(name)), app_(std::move(about), name_) {
  app_.set_help_flag("-h,--help", "print this help and exit");
  auto formatter = std::make_shared<WrappingFormatter>();
  formatter->column_width(kNameColumn);
  app_.formatter(formatter);
  app_.footer("Exit status 2 on bad input.");
}

CLI::Option* Program::AddLcmUrl(std::string* url) {
  *url = bus::kDefaultLcmUrl;
  return app_
      .add_option("--lcm-url", *url, std::string("LCM URL (default ") + bus::kDefaultLcmUrl + ")")
      ->check(CLI::Validator(
          [](const std::string& text) { return text.empty() ? "empty URL" : std::string(); },
          "URL"));
}

CLI::Option* Program::AddKey(std::string* key) {
  return app_.add_option("--key", *key,
                         "authenticate: accept commands only with a valid MAC of a key of FILE "
                         "(mode 0600) and sign what is sent (docs/SECURITY.md)");
}

CLI::Option* Program::AddRobot() {
  return app_.add_option("--robot", robot_,
                         "robot namespace of the channels: NAME/SHORT, NAME 1 to 4 characters "
                         "(docs/CONTRACTS.md)");
}

std::optional<int> Program::Parse(int argc, const char* const* argv) {
  try {
    app_.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::fputs(app_.help().c_str(), stdout);
    return 0;
  } catch (const CLI::ExtrasError&) {
    std::string extras;
    for (const auto& arg : app_.remaining()) extras += (extras.empty() ? "'" : " '") + arg + "'";
    std::fprintf(stderr, "%s: unknown argument %s\n(see %s --help)\n", name_.c_str(),
                 extras.c_str(), name_.c_str());
    return 2;
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "%s: %s\n(see %s --help)\n", name_.c_str(), e.what(), name_.c_str());
    return 2;
  }
  return std::nullopt;
}

void Program::Fail(const std::string& message) const { cli::Fail(name_, message); }

void Fail(const std::string& program, const std::string& message) {
  std::fprintf(stderr, "%s: %s\n(see %s --help)\n", program.c_str(), message.c_str(),
               program.c_str());
  std::exit(2);
}

int Guarded(const char* program, int (*body)(int, char**), int argc, char** argv) noexcept {
  try {
    return body(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", program, e.what());
  } catch (...) {
    std::fprintf(stderr, "%s: unknown error\n", program);
  }
  return 1;
}

CLI::Validator Number(double lo, double hi, bool lo_open, bool hi_open) {
  const std::string expected = "a number with " + Bound(lo) + (lo_open ? " < X " : " <= X ") +
                               (hi_open ? "< " : "<= ") + Bound(hi);
  return CLI::Validator(
      [=](const std::string& text) -> std::string {
        char* end = nullptr;
        errno = 0;
        const double v = std::strtod(text.c_str(), &end);
        const bool ok = !text.empty() && *end == '\0' && errno == 0 && std::isfinite(v) &&
                        (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
        return ok ? std::string() : "'" + text + "' is not " + expected;
      },
      (lo_open ? "(" : "[") + Bound(lo) + ", " + Bound(hi) + (hi_open ? ")" : "]"));
}

CLI::Validator Integer(long long lo, long long hi) {
  const std::string expected = "an integer in " + std::to_string(lo) + ".." + std::to_string(hi);
  return CLI::Validator(
      [=](const std::string& text) -> std::string {
        char* end = nullptr;
        errno = 0;
        const long long v = std::strtoll(text.c_str(), &end, 10);
        const bool ok = !text.empty() && *end == '\0' && errno == 0 && v >= lo && v <= hi;
        return ok ? std::string() : "'" + text + "' is not " + expected;
      },
      std::to_string(lo) + ".." + std::to_string(hi));
}

}  // namespace dbhg::cli
