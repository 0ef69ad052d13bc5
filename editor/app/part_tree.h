// The editor's part tree without ImGui (issue #16, "a part tree with counts, thickness and
// material, show / hide / isolate and colours per part"), tested headless.
//
// One row per part of the model: deck label, title, live shell count, thickness (the part's
// section thickness in the deck's length unit; else the range of the shells' own corner
// thicknesses; NaN = the deck gives none), material (id and name) and the renderer's colour
// of the part (engine::part_color, what "part colours" draws). Visibility is a view state, not
// a model change: no edit, no undo step; the renderer draws hidden parts as nothing
// (Renderer::set_part_visibility) and the lasso and box leave their nodes out.
// The panel and --actions make PartRequests; the frame loop applies them (Editor::apply_part_requests).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/model/model.h"

namespace mw::editor {

struct PartRow {
  std::uint32_t index = 0;        // part index in the model
  Label label = kNoLabel;
  std::string title;
  std::size_t shells = 0;         // live (not deleted) shells
  double thickness = 0;           // deck length unit; NaN = none given
  double thickness_max = 0;       // = thickness unless the shells' own thicknesses vary
  Label material = kNoLabel;
  std::string material_name;      // the material's title, when read
  std::array<float, 4> color{};   // engine::part_color(index)
};

// The rows of `m`, in part order. O(shells + parts).
std::vector<PartRow> part_rows(const Model& m);

// "1.5", "1.2 - 1.8", "-" for a row's thickness (deck unit).
std::string thickness_text(const PartRow& r);

// Which parts are shown: one byte per part, 1 = shown. `generation` counts changes, so the
// renderer is told only when something changed.
class PartVisibility {
 public:
  // All shown, for a model of `parts` parts (keeps the state when the count is the same).
  void reset(std::size_t parts);
  bool shown(std::uint32_t part) const { return part >= mask_.size() || mask_[part] != 0; }
  std::size_t shown_count() const;
  bool all_shown() const { return shown_count() == mask_.size(); }
  const std::vector<std::uint8_t>& mask() const { return mask_; }
  std::uint64_t generation() const { return generation_; }
  void set_shown(std::uint32_t part, bool on);
  void isolate(std::uint32_t part);  // only this part shown
  void show_all();

 private:
  std::vector<std::uint8_t> mask_;
  std::uint64_t generation_ = 0;
};

struct PartRequest {
  enum class Kind : std::uint8_t { kShow, kHide, kIsolate, kShowAll };
  Kind kind = Kind::kShowAll;
  std::uint32_t part = 0;  // part index (not kShowAll)
};
// Applies `r`; false (nothing changed) for a part index out of range.
bool apply_part_request(PartVisibility& v, const PartRequest& r);

// The part index of deck label `label`; nullopt when no part has it.
std::optional<std::uint32_t> part_by_label(const Model& m, Label label);

}  // namespace mw::editor
