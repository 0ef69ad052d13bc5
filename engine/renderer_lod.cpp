// The renderer's level of detail (engine/lod.h, engine/README.md "Level of detail"): building
// and mirroring the levels on the GPU, their per-cluster quality tallies and worst field
// values, the level a view draws, and exact picking under a level of detail (draw_exact).
#include <algorithm>
#include <cstring>
#include <limits>
#include <vector>

#include <tbb/parallel_for.h>

#include "engine/renderer.h"
#include "engine/vk_check.h"
#include "shaders/shared.h"

namespace mw::engine {

using gpu::DrawPush;

namespace {
constexpr std::size_t kLodMinShells = 32768;  // below this a frame is cheap: no level of detail
}

Status Renderer::upload_lod() {
  for (LodBuffers& l : lod_gpu_) destroy_lod_buffers(l);
  lod_gpu_.clear();
  lod_ = ShellLod{};
  if (shell_count_ < kLodMinShells) return ok_status();
  const std::size_t nn = model_nodes_;
  ShellLod lod = ShellLod::build(
      {static_cast<const float*>(positions_.mapped), nn * 3},
      {static_cast<const std::uint32_t*>(tri_index_.mapped), std::size_t(shell_count_) * 6},
      {static_cast<const std::uint32_t*>(feature_edges_.mapped), std::size_t(feature_edge_count_) * 4});
  auto mk = [&](Buffer& b, std::size_t bytes, VkBufferUsageFlags extra = 0) { return make_storage(b, bytes, extra); };
  const std::size_t levels = std::min<std::size_t>(lod.levels().size(), kMaxLodSets);
  std::vector<LodBuffers> gpu(levels);
  for (std::size_t k = 0; k < levels; ++k) {
    const LodLevel& l = lod.levels()[k];
    LodBuffers& g = gpu[k];
    const std::size_t c = l.clusters(), t = l.triangles();
    Status s = mk(g.positions, c * 3 * sizeof(float));
    if (s) s = mk(g.index, l.tris.size() * sizeof(std::uint32_t), VK_BUFFER_USAGE_INDEX_BUFFER_BIT);
    if (s) s = mk(g.tri_shell, t * sizeof(std::uint32_t));
    if (s) s = mk(g.features, l.features.size() * sizeof(std::uint32_t));
    if (s) s = mk(g.field, c * 2 * sizeof(float));
    if (s) s = mk(g.tri_field, t * 2 * sizeof(float));
    if (s) s = mk(g.markers, c * 2 * sizeof(std::uint32_t));
    if (s) s = mk(g.tally, c * 4 * sizeof(std::uint32_t));
    if (!s) {
      // No level of detail then (out of memory): the model is still drawn, shell by shell.
      for (LodBuffers& b : gpu) destroy_lod_buffers(b);
      return ok_status();
    }
    std::memset(g.tally.mapped, 0, g.tally.size);
    std::memset(g.field.mapped, 0, g.field.size);
    std::memset(g.tri_field.mapped, 0, g.tri_field.size);
    std::memcpy(g.index.mapped, l.tris.data(), l.tris.size() * sizeof(std::uint32_t));
    std::memcpy(g.tri_shell.mapped, l.tri_shell.data(), t * sizeof(std::uint32_t));
    if (!l.features.empty()) std::memcpy(g.features.mapped, l.features.data(), l.features.size() * sizeof(std::uint32_t));
  }
  lod_ = std::move(lod);
  lod_gpu_ = std::move(gpu);
  write_lod_positions();
  return ok_status();
}

void Renderer::destroy_lod_buffers(LodBuffers& l) {
  for (Buffer* b : {&l.positions, &l.index, &l.tri_shell, &l.features, &l.field, &l.tri_field, &l.markers, &l.tally})
    destroy_buffer(ctx_, *b);
}

void Renderer::write_lod_positions() {
  for (std::size_t k = 0; k < lod_gpu_.size(); ++k) {
    auto* p = static_cast<float*>(lod_gpu_[k].positions.mapped);
    const std::uint32_t n = lod_.levels()[k].clusters();
    for (std::uint32_t c = 0; c < n; ++c) lod_.mean(int(k) + 1, c, p + 3 * c);
  }
}

int Renderer::lod_level(const Camera& camera, std::uint32_t width, std::uint32_t height, const DrawOptions& opt) const {
  if (lod_gpu_.empty() || !(opt.lod_pixels > 0)) return 0;
  const int k = lod_.choose_level(camera, int(width), int(height), box_lo_, box_hi_, opt.lod_pixels);
  return std::min(k, int(lod_gpu_.size()));
}

void Renderer::tally_lod_quality(std::span<const std::uint32_t> failed, std::span<const std::uint32_t> warned) {
  const std::size_t ns = failed.size();
  // Per cluster: shells (counted at their first node), flagged shells, and whether one fails.
  struct Tally {
    std::uint32_t shells = 0, flagged = 0;
    bool fails = false;
  };
  std::vector<Tally> tally, below;
  for (std::size_t k = 0; k < lod_gpu_.size(); ++k) {
    LodBuffers& g = lod_gpu_[k];
    const LodLevel& l = lod_.levels()[k];
    const std::uint32_t clusters = l.clusters();
    tally.assign(clusters, Tally{});
    if (k == 0) {
      const auto* tri = static_cast<const std::uint32_t*>(tri_index_.mapped);
      for (std::size_t e = 0; e < ns; ++e) {
        Tally& t = tally[l.from_below[tri[6 * e]]];
        ++t.shells;
        t.flagged += (failed[e] | warned[e]) != 0;
        t.fails |= failed[e] != 0;
      }
    } else {
      for (std::size_t c = 0; c < below.size(); ++c) {
        Tally& t = tally[l.from_below[c]];
        t.shells += below[c].shells;
        t.flagged += below[c].flagged;
        t.fails |= below[c].fails;
      }
    }
    // glyphs.comp (MW_MODE_GLYPH_LOD) turns each flagged cluster into its marker.
    auto* t4 = static_cast<std::uint32_t*>(g.tally.mapped);
    for (std::uint32_t c = 0; c < clusters; ++c) {
      t4[4 * c] = tally[c].flagged;
      t4[4 * c + 1] = tally[c].shells;
      t4[4 * c + 2] = tally[c].fails ? 1u : 0u;
      t4[4 * c + 3] = 0;
    }
    below.swap(tally);
  }
}

void Renderer::update_lod_field(std::span<const float> values) {
  // Levels of detail show a field by its worst values (largest and smallest kept; the draw's
  // FieldDisplay::low_is_worse picks): a far view must not average a bad node or shell away.
  // Node field: per cluster. Shell field: per cluster of each shell's first node, then per
  // triangle over its three clusters.
  const bool node_field = values.size() == model_->nodes.size();
  const bool shell_field = values.size() == model_->shells.size();
  std::vector<float> below_hi, below_lo, hi, lo;
  const auto* tri = static_cast<const std::uint32_t*>(tri_index_.mapped);
  for (std::size_t k = 0; k < lod_gpu_.size(); ++k) {
    const LodLevel& l = lod_.levels()[k];
    const std::size_t clusters = l.clusters();
    hi.assign(clusters, -std::numeric_limits<float>::infinity());
    lo.assign(clusters, std::numeric_limits<float>::infinity());
    auto take = [&](std::uint32_t c, float vhi, float vlo) {
      if (vhi > hi[c]) hi[c] = vhi;  // NaN never wins
      if (vlo < lo[c]) lo[c] = vlo;
    };
    if (k > 0) {
      for (std::size_t i = 0; i < below_hi.size(); ++i) take(l.from_below[i], below_hi[i], below_lo[i]);
    } else if (node_field) {
      for (std::size_t n = 0; n < values.size() && n < l.from_below.size(); ++n) take(l.from_below[n], values[n], values[n]);
    } else if (shell_field) {
      for (std::size_t e = 0; e < values.size(); ++e) take(l.from_below[tri[6 * e]], values[e], values[e]);
    }
    if (node_field) {
      auto* f = static_cast<float*>(lod_gpu_[k].field.mapped);
      for (std::size_t c = 0; c < clusters; ++c) f[2 * c] = hi[c], f[2 * c + 1] = lo[c];
    } else if (shell_field) {
      auto* f = static_cast<float*>(lod_gpu_[k].tri_field.mapped);
      for (std::uint32_t t = 0; t < l.triangles(); ++t) {
        const std::uint32_t* c = l.tris.data() + 3 * t;
        f[2 * t] = std::max({hi[c[0]], hi[c[1]], hi[c[2]]});
        f[2 * t + 1] = std::min({lo[c[0]], lo[c[1]], lo[c[2]]});
      }
    }
    below_hi.swap(hi);
    below_lo.swap(lo);
  }
}

Status Renderer::draw_exact(const TargetView& t, const Camera& camera, const DrawOptions& opt, std::uint32_t x,
                            std::uint32_t y, std::uint32_t w, std::uint32_t h) {
  if (x >= t.width || y >= t.height || w == 0 || h == 0) return ok_status();
  w = std::min(w, t.width - x);
  h = std::min(h, t.height - y);
  // Cull on the CPU: the shells whose projected nodes' box touches the rectangle (a shell with a
  // node behind the eye is kept; the clipper deals with it). Chunks in parallel, joined in shell
  // order so depth ties resolve as in the full draw.
  const glm::mat4 vp(camera.view_projection(double(t.width) / double(t.height)));
  const auto* p = static_cast<const float*>(positions_.mapped);
  const float x0 = float(x) - 1, y0 = float(y) - 1, x1 = float(x + w) + 1, y1 = float(y + h) + 1;
  const float fw = float(t.width), fh = float(t.height);
  const auto* tri = static_cast<const std::uint32_t*>(tri_index_.mapped);
  constexpr std::uint32_t kChunk = 16384;
  const std::uint32_t chunks = (shell_count_ + kChunk - 1) / kChunk;
  std::vector<std::vector<std::uint32_t>> chunk_shells(chunks);
  tbb::parallel_for(std::uint32_t(0), chunks, [&](std::uint32_t ci) {
    std::vector<std::uint32_t>& out = chunk_shells[ci];
    const std::uint32_t end = std::min(shell_count_, (ci + 1) * kChunk);
    for (std::uint32_t e = ci * kChunk; e < end; ++e) {
      const std::uint32_t* n = tri + 6 * e;
      float lx = 1e30f, ly = 1e30f, hx = -1e30f, hy = -1e30f;
      bool behind = false;
      for (std::uint32_t c : {n[0], n[1], n[2], n[5]}) {
        const glm::vec4 q = vp * glm::vec4(p[3 * c], p[3 * c + 1], p[3 * c + 2], 1.0f);
        if (!(q.w > 0)) {
          behind = true;
          break;
        }
        const float sx = (q.x / q.w * 0.5f + 0.5f) * fw, sy = (q.y / q.w * 0.5f + 0.5f) * fh;
        lx = std::min(lx, sx), hx = std::max(hx, sx), ly = std::min(ly, sy), hy = std::max(hy, sy);
      }
      if (behind || !(hx < x0 || lx > x1 || hy < y0 || ly > y1)) out.push_back(e);
    }
  });
  std::vector<std::uint32_t> index, tri_shell;
  for (const std::vector<std::uint32_t>& shells : chunk_shells)
    for (std::uint32_t e : shells)
      for (int half = 0; half < 2; ++half) {
        const std::uint32_t* v = tri + 6 * e + 3 * half;
        if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2]) continue;
        index.insert(index.end(), v, v + 3);
        tri_shell.push_back(e);
      }
  vkDeviceWaitIdle(ctx_.device());
  const std::size_t ib = std::max<std::size_t>(index.size() * 4, 16), sb = std::max<std::size_t>(tri_shell.size() * 4, 16);
  bool rebind = false;
  if (exact_index_.size < ib) {
    destroy_buffer(ctx_, exact_index_);
    Result<Buffer> b = create_buffer(ctx_, ib, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_INDEX_BUFFER_BIT);
    if (!b) return b.take_error();
    exact_index_ = *b;
  }
  if (exact_tri_shell_.size < sb) {
    destroy_buffer(ctx_, exact_tri_shell_);
    Result<Buffer> b = create_buffer(ctx_, sb, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
    if (!b) return b.take_error();
    exact_tri_shell_ = *b;
    rebind = true;
  }
  if (!index.empty()) std::memcpy(exact_index_.mapped, index.data(), index.size() * 4);
  if (!tri_shell.empty()) std::memcpy(exact_tri_shell_.mapped, tri_shell.data(), tri_shell.size() * 4);
  if (rebind) write_descriptors();
  const VkDescriptorSet set = lod_sets_[kMaxLodSets];
  return ctx_.submit_and_wait([&](VkCommandBuffer cmd) {
    begin_scene_pass(cmd, t, opt);
    if (!index.empty()) {
      const VkViewport viewport{0, 0, float(t.width), float(t.height), 0, 1};
      const VkRect2D sc{{std::int32_t(x), std::int32_t(y)}, {w, h}};
      vkCmdSetViewport(cmd, 0, 1, &viewport);
      vkCmdSetScissor(cmd, 0, 1, &sc);
      DrawPush pc{};
      fill_push(pc, t, camera, opt);
      pc.mode = MW_MODE_FILL;
      pc.field_kind |= MW_FIELD_NAMED_TRIS;  // the fill names each triangle's shell from the set
      vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, layout_, 0, 1, &set, 0, nullptr);
      vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, fill_);
      vkCmdPushConstants(cmd, layout_, kPushStages, 0, sizeof(pc), &pc);
      vkCmdBindIndexBuffer(cmd, exact_index_.buffer, 0, VK_INDEX_TYPE_UINT32);
      vkCmdDrawIndexed(cmd, std::uint32_t(index.size()), 1, 0, 0, 0);
    }
    vkCmdEndRenderPass(cmd);
  });
}

}  // namespace mw::engine
