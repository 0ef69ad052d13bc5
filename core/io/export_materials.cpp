#include "core/io/export_materials.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>

#include "core/io/export_format.h"

namespace mw::io {

namespace {

// "*MAT_ELASTIC_TITLE" -> "MAT_ELASTIC", "/mat/law1" -> "/MAT/LAW1": the model's name alone.
std::string model_name(std::string_view keyword) {
  std::string k(keyword);
  for (char& c : k)
    if (c >= 'a' && c <= 'z') c = static_cast<char>(c - 'a' + 'A');
  if (!k.empty() && k[0] == '*') k.erase(0, 1);
  constexpr std::string_view kTitle = "_TITLE";
  if (k.size() > kTitle.size() && k.compare(k.size() - kTitle.size(), kTitle.size(), kTitle) == 0)
    k.resize(k.size() - kTitle.size());
  return k;
}

bool one_of(const std::string& k, std::initializer_list<std::string_view> names) {
  return std::find(names.begin(), names.end(), k) != names.end();
}

// Isotropic linear elastic in the source: the targets' elastic cards hold all of it. (An
// Abaqus *MATERIAL is taken as its first *ELASTIC / *DENSITY line, what the reader keeps.)
bool is_elastic_model(const std::string& k) {
  return one_of(k, {"MAT_ELASTIC", "MAT_001", "MAT1", "/MAT/LAW1", "/MAT/ELAST", "MATERIAL"});
}

bool is_rigid_model(const std::string& k) { return one_of(k, {"MAT_RIGID", "MAT_020", "/MAT/LAW13", "/MAT/RIGID"}); }

std::string describe(const ExportMaterial& m) {
  std::string s = "material " + (m.id == kNoLabel ? std::string("?") : std::to_string(m.id));
  if (!m.keyword.empty() || !m.title.empty()) {
    s += " (";
    s += m.keyword;
    if (!m.title.empty()) s += (m.keyword.empty() ? "\"" : " \"") + m.title + "\"";
    s += ")";
  }
  return s;
}

}  // namespace

std::string abaqus_material_name(Label id) {
  return id < 0 ? "MATM" + std::to_string(-id) : "MAT" + std::to_string(id);
}

std::vector<std::uint8_t> parts_with_shells(const Model& model) {
  // On all cores: each part's flag is set once (read first, so the cores do not trade its
  // cache line back and forth for every shell).
  const std::size_t parts = model.parts.size();
  std::vector<std::atomic<std::uint8_t>> seen(parts);
  const Shells& sh = model.shells;
  reduce_rows(sh.size(), 0, [&](std::size_t e0, std::size_t e1, int) {
    for (std::size_t e = e0; e < e1; ++e) {
      const std::uint32_t p = sh.part[e];
      if (!(sh.flags[e] & kShellDeleted) && p < parts && seen[p].load(std::memory_order_relaxed) == 0)
        seen[p].store(1, std::memory_order_relaxed);
    }
    return 0;
  }, [](int, int) { return 0; });
  std::vector<std::uint8_t> has(parts, 0);
  for (std::size_t p = 0; p < parts; ++p) has[p] = seen[p].load(std::memory_order_relaxed);
  return has;
}

ExportMaterialPlan plan_export_materials(const Model& model, std::span<const std::uint8_t> written, bool orphans,
                                         const char* target_name, bool needs_density, Diagnostics& warnings) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  const Materials& mats = model.materials;
  ExportMaterialPlan plan;
  plan.of_part.assign(model.parts.size(), kNoIndex);
  std::map<Label, std::uint32_t> by_id;  // written id -> source part index that first named it
  Label max_id = 0;
  bool any_unnamed = orphans;
  std::vector<std::size_t> unnamed_parts;
  for (std::size_t p = 0; p < model.parts.size(); ++p) {
    if (p >= written.size() || !written[p]) continue;
    const Part& part = model.parts[p];
    if (part.material == kNoLabel) {
      any_unnamed = true;
      unnamed_parts.push_back(p);
      continue;
    }
    max_id = std::max(max_id, part.material);
    by_id.emplace(part.material, static_cast<std::uint32_t>(p));
  }
  for (const auto& [id, p] : by_id) {
    const Part& part = model.parts[p];
    ExportMaterial m;
    m.id = id;
    m.youngs_modulus = m.poisson_ratio = m.density = kNaN;
    const std::uint32_t src = part.material_index < mats.size() ? part.material_index : mats.find(id);
    std::string lost;
    if (src == kNoIndex || src >= mats.size()) {
      lost = "is not defined in the source deck";
    } else {
      m.title = mats.name[src];
      m.keyword = mats.keyword[src];
      const std::string k = model_name(m.keyword);
      const double e = mats.youngs_modulus[src], nu = mats.poisson_ratio[src], rho = mats.density[src];
      const bool elastic_known = std::isfinite(e) && e > 0 && std::isfinite(nu) && nu > -1 && nu < 0.5;
      if (!elastic_known) {
        lost = "has no Young's modulus and Poisson ratio that Meshwright reads (model " +
               (k.empty() ? std::string("?") : k) + "); its values are not written and must be defined before a run";
      } else {
        m.youngs_modulus = e;
        m.poisson_ratio = nu;
        m.density = std::isfinite(rho) && rho > 0 ? rho : kNaN;
        if (is_elastic_model(k)) {
          m.carry = MaterialCarry::kExact;
        } else {
          m.carry = MaterialCarry::kElasticOnly;
          lost = std::string("is written as linear elastic (E, nu, rho only): its ") +
                 (is_rigid_model(k) ? "rigid-body behaviour is" : "plasticity, curves and failure data are") +
                 " dropped";
        }
        if (needs_density && std::isnan(m.density))
          lost += (lost.empty() ? "" : "; it ") + std::string("has no density (blank in the output)");
      }
    }
    if (!lost.empty()) m.warning = warnings.size();
    if (!lost.empty())
      warnings.push_back({Severity::kWarning, {}, 0, 0, m.keyword,
                          describe(m) + " " + lost + " (" + target_name + " export)"});
    plan.materials.push_back(std::move(m));
  }
  for (std::size_t p = 0; p < model.parts.size(); ++p)
    if (p < written.size() && written[p] && model.parts[p].material != kNoLabel) {
      const auto it = std::lower_bound(plan.materials.begin(), plan.materials.end(), model.parts[p].material,
                                       [](const ExportMaterial& m, Label id) { return m.id < id; });
      plan.of_part[p] = static_cast<std::uint32_t>(it - plan.materials.begin());
    }
  if (any_unnamed) {
    ExportMaterial m;
    m.id = max_id + 1;
    m.youngs_modulus = m.poisson_ratio = m.density = kNaN;
    m.warning = warnings.size();
    plan.unnamed = static_cast<std::uint32_t>(plan.materials.size());
    plan.materials.push_back(std::move(m));
    for (std::size_t p : unnamed_parts) plan.of_part[p] = plan.unnamed;
    std::string labels;
    for (std::size_t i = 0; i < unnamed_parts.size() && i < 10; ++i)
      labels += (i ? ", " : "") + std::to_string(model.parts[unnamed_parts[i]].label);
    if (unnamed_parts.size() > 10) labels += ", ...";
    warnings.push_back({Severity::kWarning, {}, 0, 0, {},
                        std::to_string(unnamed_parts.size()) + " part(s)" + (orphans ? " and shells naming no part" : "") +
                            " name no material" + (labels.empty() ? "" : " (parts " + labels + ")") +
                            ": they share material " + std::to_string(max_id + 1) +
                            ", written without values, to be defined before a run (" + target_name + " export)"});
  }
  return plan;
}

}  // namespace mw::io
