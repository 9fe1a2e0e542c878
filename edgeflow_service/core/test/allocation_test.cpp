// Proves EdgeFlow::update performs no heap allocation after construction: this binary replaces
// the global operator new/delete with counting versions.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <string>

#include "edgeflight/edgeflow/edgeflow.hpp"
#include "edgeflight/edgeflow_test/synthetic.hpp"

namespace {
std::atomic<long> g_allocations{0};
}

void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, std::align_val_t a) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::aligned_alloc(static_cast<std::size_t>(a), (n + static_cast<std::size_t>(a) - 1) /
                                                                     static_cast<std::size_t>(a) *
                                                                     static_cast<std::size_t>(a))) {
    return p;
  }
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }

namespace edgeflight::edgeflow {
namespace {

TEST(Allocation, CounterWorks) {
  const long before = g_allocations.load();
  // A direct call (unlike a new-expression) may not be elided by the optimiser.
  void* p = ::operator new(16);
  ::operator delete(p);
  EXPECT_EQ(g_allocations.load() - before, 1);
}

TEST(Allocation, UpdateNeverAllocates) {
  testing::Photo photo;
  std::string err;
  ASSERT_TRUE(testing::load_photo(testing::photo_path("grass.png"), photo, err)) << err;
  // Slow, fast (cross-axis compensation strips), rotation offsets, stereo, bad input, resets.
  testing::Motion slow;
  slow.frames = 14;
  slow.vx_px = 0.1;
  slow.vy_px = -0.2;
  slow.stereo_disparity_px = 6.0;
  testing::Motion fast = slow;
  fast.frames = 10;
  fast.vx_px = 5.0;
  fast.vy_px = 0.1;
  testing::RenderedSequence a, b;
  ASSERT_TRUE(testing::render_sequence(photo, slow, a, err)) << err;
  ASSERT_TRUE(testing::render_sequence(photo, fast, b, err)) << err;
  for (const GradientKind kind : {GradientKind::kCentralDifference, GradientKind::kSobel}) {
    Config cfg;
    cfg.gradient = kind;
    EdgeFlow ef(cfg);
    const long before = g_allocations.load();
    double t = 0.0;
    int valid = 0;
    for (int pass = 0; pass < 2; ++pass) {
      for (std::size_t i = 0; i < a.left.size(); ++i) {
        valid += ef.update(testing::view(a.left[i]), testing::view(a.right[i]), Shift{0.5f, -0.2f}, t += 0.1).valid;
      }
      for (std::size_t i = 0; i < b.left.size(); ++i) {
        valid += ef.update(testing::view(b.left[i]), testing::view(b.right[i]), Shift{}, t += 0.1).valid;
      }
      ef.update(ImageView{}, ImageView{}, Shift{}, t + 1.0);                       // null
      ef.update(testing::view(a.left[0]), ImageView{}, Shift{}, t);                 // stamp not increasing
      ef.reset();
    }
    EXPECT_EQ(g_allocations.load() - before, 0) << "allocations inside update()";
    EXPECT_GT(valid, 20);
  }
}

}  // namespace
}  // namespace edgeflight::edgeflow
