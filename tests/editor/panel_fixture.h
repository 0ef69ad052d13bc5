// The scripted document of the panel tests: a small generated rail with tangential noise (so a
// relaxation moves nodes and some shells fail the crash preset), and bit-for-bit snapshots.
#pragma once

#include <doctest/doctest.h>

#include <cstring>
#include <vector>

#include "core/edit/document.h"
#include "core/generate/generate.h"

namespace mw::test {

inline edit::Document noisy_rail(double noise = 0.35, double length = 200) {
  generate::Options o;
  o.preset = generate::Preset::kRail;
  o.length = length;
  o.noise = noise;
  auto g = generate::generate(o);
  REQUIRE(g.ok());
  io::Deck deck;
  deck.model = std::move(g->model);
  return edit::Document(std::move(deck));
}

struct Positions {
  std::vector<double> x, y, z;
  explicit Positions(const edit::Document& d) : x(d.model().nodes.x), y(d.model().nodes.y), z(d.model().nodes.z) {}
  bool operator==(const Positions& o) const {
    auto same = [](const std::vector<double>& a, const std::vector<double>& b) {
      return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
    };
    return same(x, o.x) && same(y, o.y) && same(z, o.z);
  }
};

}  // namespace mw::test
