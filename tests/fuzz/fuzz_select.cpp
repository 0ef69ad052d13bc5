// libFuzzer target for selection expressions (core/select): any byte string must parse into an
// expression or an Error, and a parsed one must evaluate on a small generated model into a
// mask of one byte per node or an Error: never a crash, a stack overflow, a hang or a
// sanitizer report.
#include <cstdint>
#include <cstdlib>
#include <string_view>
#include <vector>

#include "core/model/model.h"
#include "core/select/selection.h"

namespace {

// 6 x 4 quads, nodes 1..35 and shells 1..24 with gaps (labels * 10 above 12), in two parts
// titled "Rail" and "Pillar \xff" (a Latin-1 byte); one shell deleted; some nodes selected
// and locked.
mw::Model make_model() {
  mw::Model m;
  m.parts.push_back(mw::Part{.label = 3, .title = "Rail"});
  m.parts.push_back(mw::Part{.label = 7, .title = "Pillar \xff"});
  constexpr int nx = 6, ny = 4;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      const int k = j * (nx + 1) + i + 1;
      m.nodes.add(k > 12 ? k * 10 : k, i, j, 0.0);
    }
  auto id = [](int i, int j) { return static_cast<std::uint32_t>(j * (nx + 1) + i); };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i)
      m.shells.add(j * nx + i + 1, j < 2 ? 0 : 1, {id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)},
                   mw::ShellType::kQuad4);
  m.shells.flags[5] |= mw::kShellDeleted;
  for (std::size_t i = 0; i < m.nodes.size(); i += 3) m.nodes.flags[i] |= mw::kNodeSelected;
  for (std::size_t i = 1; i < m.nodes.size(); i += 5) m.nodes.flags[i] |= mw::kNodeLocked;
  return m;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const mw::Model model = make_model();
  static const std::vector<std::uint8_t> lasso = [] {
    std::vector<std::uint8_t> v(model.nodes.size(), 0);
    for (std::size_t i = 0; i < v.size(); i += 2) v[i] = 1;
    return v;
  }();
  const mw::select::Sources sources{.sets = {{.name = "lasso", .mask = lasso}}};
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  mw::Result<mw::select::Expression> expr = mw::select::parse(text);
  if (!expr) {
    if (expr.error().column < 1 || static_cast<std::size_t>(expr.error().column) > size + 1) std::abort();
    return 0;
  }
  if (expr->root < 0 || static_cast<std::size_t>(expr->root) >= expr->nodes.size()) std::abort();
  mw::Result<std::vector<std::uint8_t>> mask = mw::select::evaluate(*expr, model, sources);
  if (!mask) {
    if (mask.error().code == mw::ErrorCode::kInternal) std::abort();  // a parsed tree is well formed
    return 0;
  }
  if (mask->size() != model.nodes.size()) std::abort();
  for (std::uint8_t v : *mask)
    if (v > 1) std::abort();
  return 0;
}
