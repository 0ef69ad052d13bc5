// judge_written: the read-back, put-back and write-again loop of the acceptance guard on the
// written deck (written_guard.h).
#include "editor/cli/written_guard.h"

#include <cstdint>
#include <iostream>
#include <unordered_map>
#include <vector>

#include "core/relax/midside.h"
#include "core/topology/topology.h"

namespace mw::cli {

Result<WrittenJudgement> judge_written(edit::Document& doc, const Model& before, const Topology& topo,
                                       relax::RelaxResult& result, const relax::RelaxParams& params,
                                       const quality::Criteria& criteria, const std::string& output,
                                       const io::WritePolicy& policy, bool hold, io::WriteReport& written,
                                       std::span<const std::uint8_t> fails_in_memory) {
  WrittenJudgement out;
  std::unordered_map<Label, std::uint32_t> shell_of;  // only needed to skip the in-memory failures
  if (!fails_in_memory.empty())
    for (std::size_t s = 0; s < before.shells.size(); ++s) shell_of.emplace(before.shells.label[s], static_cast<std::uint32_t>(s));
  const Model& model = doc.model();
  for (int round = 0;; ++round) {
    Result<io::Deck> back = io::read_deck(output);
    if (!back) {
      std::cerr << "warning: the written deck could not be read back to judge it: " << back.error().to_string() << "\n";
      out.known = false;
      break;
    }
    const Topology back_topo = build_topology(back->model);
    out.quality_after = relax::criteria_counts(back->model, back_topo, criteria);
    out.newly = relax::newly_failing(before, topo, back->model, back_topo, criteria, hold ? SIZE_MAX : 10);
    out.known = true;
    if (!hold || out.newly.count == 0 || round == 100) break;
    relax::NewlyFailing put_back = out.newly;
    if (!fails_in_memory.empty())
      std::erase_if(put_back.first, [&](const std::pair<Label, std::uint32_t>& entry) {
        const auto it = shell_of.find(entry.first);
        return it != shell_of.end() && it->second < fails_in_memory.size() && fails_in_memory[it->second];
      });
    const std::size_t restored = relax::restore_newly_failing(before, put_back, result);
    if (restored == 0) break;
    relax::refresh_midside_nodes(before, params, result);  // mid-side nodes follow the corners put back
    out.restored += restored;
    // The nodes put back go to their input positions, the others stay where they are: one more edit.
    std::vector<NodeIndex> nodes;
    std::vector<double> x, y, z;
    std::vector<std::uint8_t> in_result(model.nodes.size(), 0);
    for (std::size_t k = 0; k < result.nodes.size(); ++k) {
      in_result[result.nodes[k]] = 1;
      nodes.emplace_back(result.nodes[k]);
      x.push_back(result.x[k]), y.push_back(result.y[k]), z.push_back(result.z[k]);
    }
    for (std::size_t i = 0; i < model.nodes.size() && i < before.nodes.size(); ++i)
      if (!in_result[i] && (model.nodes.x[i] != before.nodes.x[i] || model.nodes.y[i] != before.nodes.y[i] ||
                            model.nodes.z[i] != before.nodes.z[i])) {
        nodes.emplace_back(static_cast<std::uint32_t>(i));
        x.push_back(before.nodes.x[i]), y.push_back(before.nodes.y[i]), z.push_back(before.nodes.z[i]);
      }
    Result<edit::Edit> back_edit = edit::move_nodes_edit(doc, nodes, x, y, z, "put back nodes the rounding failed");
    if (!back_edit) return back_edit.error();
    if (Result<edit::ApplyReport> applied = doc.apply_step(std::move(*back_edit)); !applied) return applied.error();
    Result<io::WriteReport> again = doc.save(output, policy);
    if (!again) return again.error();
    written = std::move(*again);
  }
  return out;
}

}  // namespace mw::cli
