#include <doctest/doctest.h>

#include <vector>

#include "core/model/labels.h"

using namespace mw;

TEST_CASE("LabelMap finds dense and sparse labels and reports duplicates") {
  for (Label scale : {Label{1}, Label{1000003}}) {
    std::vector<Label> labels = {5 * scale, 1 * scale, 9 * scale, 3 * scale, 9 * scale};
    LabelMap m;
    m.build(labels);
    CHECK(m.find(5 * scale) == 0);
    CHECK(m.find(1 * scale) == 1);
    CHECK(m.find(9 * scale) == 2);  // first occurrence wins
    CHECK(m.find(3 * scale) == 3);
    CHECK(m.find(4 * scale) == kNoIndex);
    CHECK(m.find(-1) == kNoIndex);
    REQUIRE(m.duplicates().size() == 1);
    CHECK(m.duplicates()[0].first == 9 * scale);
    CHECK(m.duplicates()[0].second == 4);
    CHECK(m.max_label() == 9 * scale);
  }
}

TEST_CASE("LabelMap: large rising label runs (the parallel path) map like the general one") {
  // Rising labels with gaps: dense (gaps of 1-3) and sparse (gaps of 1000); then the same
  // labels with one pair swapped, which takes the general path, and one duplicate.
  for (Label gap : {Label{3}, Label{1000}}) {
    std::vector<Label> labels;
    for (Label l = 7; labels.size() < 200000; l += 1 + static_cast<Label>(labels.size() % 7 == 0) * (gap - 1))
      labels.push_back(l);
    LabelMap rising;
    rising.build(labels);
    CHECK(rising.duplicates().empty());
    CHECK(rising.max_label() == labels.back());
    std::size_t wrong = 0;
    for (std::size_t i = 0; i < labels.size(); ++i) {
      wrong += rising.find(labels[i]) != i;
      wrong += rising.find(labels[i] + 1) != (i + 1 < labels.size() && labels[i + 1] == labels[i] + 1 ? i + 1 : kNoIndex);
    }
    CHECK(wrong == 0);
    CHECK(rising.find(6) == kNoIndex);
    CHECK(rising.find(labels.back() + 1) == kNoIndex);

    std::vector<Label> swapped = labels;
    std::swap(swapped[1000], swapped[1001]);
    LabelMap general;
    general.build(swapped);
    CHECK(general.duplicates().empty());
    CHECK(general.find(labels[1000]) == 1001);
    CHECK(general.find(labels[1001]) == 1000);
    CHECK(general.find(labels[5000]) == 5000);

    std::vector<Label> twice = labels;
    twice[150000] = twice[149999];
    LabelMap dup;
    dup.build(twice);
    REQUIRE(dup.duplicates().size() == 1);
    CHECK(dup.duplicates()[0].second == 150000);
    CHECK(dup.find(twice[150000]) == 149999);
  }
}

TEST_CASE("LabelMap of consecutive rising labels needs no table and finds every label") {
  std::vector<Label> labels(100000);
  for (std::size_t i = 0; i < labels.size(); ++i) labels[i] = 7000 + static_cast<Label>(i);
  LabelMap m;
  m.build(labels);
  CHECK(m.memory_bytes() == 0);
  CHECK(m.find(7000) == 0);
  CHECK(m.find(7000 + 54321) == 54321);
  CHECK(m.find(7000 + 99999) == 99999);
  CHECK(m.find(6999) == kNoIndex);
  CHECK(m.find(7000 + 100000) == kNoIndex);
  CHECK(m.duplicates().empty());
  // One gap: a table again, and the labels after the gap still map to their indices.
  for (std::size_t i = 60000; i < labels.size(); ++i) labels[i] += 5;
  m.build(labels);
  CHECK(m.memory_bytes() > 0);
  CHECK(m.find(7000 + 60000) == kNoIndex);
  CHECK(m.find(7000 + 60005) == 60000);
  CHECK(m.find(7000 + 59999) == 59999);
  // Rebuilt from a sparse list after a consecutive one: no stale fast path.
  m.build(std::vector<Label>{1, 1000000000});
  CHECK(m.find(2) == kNoIndex);
  CHECK(m.find(1000000000) == 1);
}
