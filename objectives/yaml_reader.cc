#include "objectives/yaml_reader.h"

#include <fstream>
#include <sstream>

namespace dbhg::objectives {

LoadError::LoadError(SourceMark mark, std::string field, const std::string& message)
    : std::runtime_error(FormatMark(mark) + ": " + field + ": " + message),
      mark_(std::move(mark)),
      field_(std::move(field)) {}

std::string FormatMark(const SourceMark& mark) {
  std::ostringstream out;
  out << mark.file << ":" << mark.line << ":" << mark.column;
  return out.str();
}

SourceMark MarkOf(const std::string& file, const YAML::Node& node) {
  SourceMark mark;
  mark.file = file;
  const YAML::Mark m = node.Mark();
  if (m.line >= 0) {
    mark.line = m.line + 1;
    mark.column = m.column + 1;
  }
  return mark;
}

std::string Join(const std::vector<std::string>& items) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i > 0) out += ", ";
    out += items[i];
  }
  return out;
}

YAML::Node ParseYaml(const std::string& text, const std::string& file) {
  try {
    return YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    SourceMark mark{file, e.mark.line + 1, e.mark.column + 1};
    throw LoadError(mark, "(document)", "YAML syntax error: " + e.msg);
  }
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw LoadError(SourceMark{path, 0, 0}, "(file)", "cannot open file for reading");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

}  // namespace dbhg::objectives
