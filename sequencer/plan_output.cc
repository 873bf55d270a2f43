// dbhg_plan's outputs of a plan result: its JSON (--json) and Graphviz (--dot).
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "sequencer/json_writer.h"
#include "sequencer/planner.h"

namespace dbhg::sequencer {
namespace {

json::Json NodeJson(const core::HierarchyDescription& h, const core::NodeDescription& node) {
  std::vector<std::string> controls;
  for (int c = 0; c < core::kControlCount; ++c) {
    if ((node.controls & (1U << c)) != 0) {
      controls.emplace_back(core::Name(static_cast<core::Control>(c)));
    }
  }
  json::Json out = {
      {"kind", node.kind == core::NodeKind::kArbiter ? "arbiter" : "behavior"},
      {"parent", node.parent},
      {"type", std::string(node.type.view())},
      {"name", std::string(node.name.view())},
      {"rank", node.rank},
      {"seq", node.seq},
      {"vote", {{"min", json::Number(node.vote_min)}, {"max", json::Number(node.vote_max)}}},
      {"controls", json::StringArray(controls)}};
  if (node.kind == core::NodeKind::kBehavior) {
    out["params"] = json::Params(node.params);
    json::Json gates = json::Json::array();
    for (const auto& gate : node.gates) {
      gates.push_back(
          {{"condition",
            std::string(h.conditions[static_cast<std::size_t>(gate.condition)].name.view())},
           {"value", gate.value}});
    }
    out["enable_when"] = std::move(gates);
  }
  return out;
}

json::Json CompositeJson(const CompositeDesc& c) {
  std::vector<std::string> controls;
  for (auto k : c.controls) controls.emplace_back(core::Name(k));
  return {{"initial",
           {{"active", json::StringArray(c.initial_active)},
            {"passive", json::StringArray(c.initial_passive)}}},
          {"post", {{"add", json::StringArray(c.adds)}, {"delete", json::StringArray(c.deletes)}}},
          {"data", json::DataArray(c.data)},
          {"goals", json::StringArray(c.goals)},
          {"controls", json::StringArray(controls)},
          {"vote", {{"min", json::Number(c.vote_min)}, {"max", json::Number(c.vote_max)}}}};
}

json::Json PlanResultJson(const PlanResult& r) {
  json::Json nodes = json::Json::array();
  for (const auto& node : r.hierarchy.nodes) nodes.push_back(NodeJson(r.hierarchy, node));
  json::Json conditions = json::Json::array();
  for (const auto& c : r.hierarchy.conditions) {
    conditions.push_back(
        {{"name", std::string(c.name.view())}, {"params", json::Params(c.params)}});
  }
  std::vector<core::DataSource> data;
  for (int i = 0; i < core::kDataSourceCount; ++i) {
    if ((r.hierarchy.data_mask & (1U << i)) != 0) data.push_back(static_cast<core::DataSource>(i));
  }
  json::Json ordering = json::Json::array();
  for (const auto& [before, after] : r.ordering) ordering.push_back({before, after});
  json::Json links = json::Json::array();
  for (const auto& k : r.links) {
    links.push_back(
        {{"producer", k.producer.empty() ? json::Json(nullptr) : json::Json(k.producer)},
         {"condition", k.condition},
         {"consumer", k.consumer}});
  }
  json::Json left_out = json::Json::array();
  for (const auto& l : r.left_out) {
    left_out.push_back({{"name", l.name},
                        {"missing_data", json::DataArray(l.missing_data)},
                        {"reason", l.reason}});
  }
  json::Json witness = json::Json::object();
  for (const auto& [condition, value] : r.validation.witness) witness[condition] = value;
  return {{"name", r.op_name},
          {"status", r.status == PlanStatus::kOk ? "ok" : "failed"},
          {"arbiter", r.arbiter.empty() ? json::Json(nullptr) : json::Json(r.arbiter)},
          {"behaviors", json::StringArray(r.behaviors)},
          {"hierarchy",
           {{"nodes", std::move(nodes)},
            {"conditions", std::move(conditions)},
            {"data", json::DataArray(data)}}},
          {"ordering", std::move(ordering)},
          {"links", std::move(links)},
          {"composite", CompositeJson(r.composite)},
          {"left_out", std::move(left_out)},
          {"validation",
           {{"ran", r.validation.ran},
            {"passed", r.validation.passed},
            {"free_conditions", json::StringArray(r.validation.free_conditions)},
            {"assignments_tried", r.validation.assignments_tried},
            {"truncated", r.validation.truncated},
            {"witness", std::move(witness)}}},
          {"explanation", json::StringArray(r.explanation)}};
}

// A Graphviz string: quotes escaped, line breaks as \n.
std::string DotQuote(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') {
      out.push_back('\\');
      out.push_back(c);
    } else if (c == '\n') {
      out += "\\n";
    } else {
      out.push_back(c);
    }
  }
  return out + "\"";
}

}  // namespace

std::string PlanResultToJson(const PlanResult& r) { return json::Dump(PlanResultJson(r)); }

std::string PlanResultsToJson(const std::vector<PlanResult>& results) {
  json::Json ops = json::Json::array();
  for (const auto& r : results) ops.push_back(PlanResultJson(r));
  return json::Dump({{"ops", std::move(ops)}});
}

std::string PlanResultsToDot(const std::vector<PlanResult>& results) {
  std::ostringstream out;
  out << "digraph dbhg {\n  rankdir=TB;\n  node [fontname=\"Helvetica\", fontsize=10];\n";
  for (std::size_t k = 0; k < results.size(); ++k) {
    const auto& r = results[k];
    const std::string prefix = "op" + std::to_string(k) + "_";
    out << "  subgraph cluster_" << k << " {\n    label="
        << DotQuote(r.op_name + (r.status == PlanStatus::kOk ? "" : " (failed)")) << ";\n";
    if (r.hierarchy.nodes.empty() || r.status != PlanStatus::kOk) {
      std::string text = r.status == PlanStatus::kOk ? "empty" : "Failed";
      for (const auto& e : r.explanation) {
        // Wrap at spaces near 90 columns so long explanations stay readable.
        std::string line;
        for (char c : e) {
          line.push_back(c);
          if (c == ' ' && line.size() >= 90) {
            text += "\n" + line;
            line.clear();
          }
        }
        text += "\n" + line;
      }
      out << "    " << prefix << "failed [shape=note, label=" << DotQuote(text) << "];\n";
    }
    if (r.status == PlanStatus::kOk) {
      const auto& h = r.hierarchy;
      for (std::size_t i = 0; i < h.nodes.size(); ++i) {
        const auto& n = h.nodes[i];
        std::string label;
        if (n.kind == core::NodeKind::kArbiter) {
          label = n.type.c_str();
          out << "    " << prefix << i << " [shape=box, style=rounded, label=" << DotQuote(label)
              << "];\n";
        } else {
          label = std::string(n.name.view()) + "\n(" + n.type.c_str() + ", rank " +
                  std::to_string(n.rank) + ", seq " + std::to_string(n.seq) + ")";
          for (const auto& [c, v] : n.gates) {
            label += "\nwhen " + std::string(v ? "" : "not ") +
                     h.conditions[static_cast<std::size_t>(c)].name.c_str();
          }
          out << "    " << prefix << i << " [shape=ellipse, label=" << DotQuote(label) << "];\n";
        }
        if (n.parent >= 0) out << "    " << prefix << n.parent << " -> " << prefix << i << ";\n";
      }
      std::map<std::string, std::size_t> index;
      for (std::size_t i = 0; i < h.nodes.size(); ++i) {
        if (h.nodes[i].kind == core::NodeKind::kBehavior) index[h.nodes[i].name.c_str()] = i;
      }
      // Orderings: a causal link's is labelled with its condition (blue), the others (threats
      // resolved by ordering) "before".
      for (const auto& [a, b] : r.ordering) {
        std::string conditions;
        for (const auto& link : r.links) {
          if (link.producer != a || link.consumer != b) continue;
          conditions += (conditions.empty() ? "" : ", ") + link.condition;
        }
        out << "    " << prefix << index[a] << " -> " << prefix << index[b]
            << " [style=dashed, constraint=false, "
            << (conditions.empty() ? std::string("color=gray40, label=\"before\"")
                                   : "color=blue, fontcolor=blue, label=" + DotQuote(conditions))
            << "];\n";
      }
    }
    out << "  }\n";
  }
  out << "}\n";
  return out.str();
}

}  // namespace dbhg::sequencer
