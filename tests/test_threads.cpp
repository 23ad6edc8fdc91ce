// Bit-identical results for any thread count: a flowing pile advanced with
// 1, 2 and 3 threads (more than this machine's cores) from the same state,
// and from its saved state, at each accuracy preset and for each kind of law
// the contact loop is compiled for (linear, frictionless, monodisperse).
#include <gtest/gtest.h>

#include <cstdint>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "chute/accuracy.hpp"
#include "chute/contact_law.hpp"
#include "chute/depth_profile.hpp"
#include "chute/pile_summary.hpp"
#include "chute/scene.hpp"
#include "chute/work_split.hpp"
#include "test_util.hpp"

namespace chute {
namespace {

// The parts always cover the items exactly, in thread order; a thread that
// was twice as slow ends with about a third of the work.
TEST(WorkSplit, PartsCoverTheItemsAndFollowTheThreadsSpeeds) {
  WorkSplit split;
  auto expect_cover = [&](std::size_t count, int n) {
    std::size_t next = 0;
    for (int t = 0; t < n; ++t) {
      const WorkSplit::Part p = split.part(count, t, n);
      ASSERT_EQ(p.begin, next) << "thread " << t << " of " << n << ", " << count << " items";
      ASSERT_LE(p.begin, p.end);
      next = p.end;
    }
    ASSERT_EQ(next, count) << n << " threads, " << count << " items";
  };
  for (std::size_t count : {0u, 1u, 7u, 6000u}) expect_cover(count, 2);  // before any rebalance: equal
  EXPECT_EQ(split.part(6000, 0, 2).end, 3000u);
  split.rebalance(2);
  for (int step = 0; step < 200; ++step) {
    // Thread 1 takes twice as long per item as thread 0.
    split.add_busy(0, 1.0 * split.share(0));
    split.add_busy(1, 2.0 * split.share(1));
    split.rebalance(2);
  }
  EXPECT_NEAR(split.share(0), 2.0 / 3.0, 1e-3);
  EXPECT_NEAR(static_cast<double>(split.part(6000, 1, 2).end - split.part(6000, 1, 2).begin), 2000.0, 2.0);
  for (std::size_t count : {0u, 1u, 7u, 6000u, 123457u}) expect_cover(count, 2);
  // A step without measurements keeps the parts; another team size starts equal.
  split.rebalance(2);
  EXPECT_NEAR(split.share(0), 2.0 / 3.0, 1e-3);
  split.rebalance(3);
  EXPECT_NEAR(split.share(0), 1.0 / 3.0, 1e-12);
  for (std::size_t count : {0u, 5u, 6000u}) expect_cover(count, 3);
  // A team the split was not sized for gets equal parts.
  for (std::size_t count : {0u, 5u, 6000u}) expect_cover(count, 4);
  // No thread is starved, however slow it was measured.
  for (int step = 0; step < 500; ++step) {
    split.add_busy(0, 1.0);
    split.add_busy(1, 1.0);
    split.add_busy(2, 1000.0);
    split.rebalance(3);
  }
  EXPECT_GE(split.share(2), 0.25 / 3.0 * 0.9);
  expect_cover(6000, 3);
}

#ifdef _OPENMP
// The energies and the summary's sums are those of one loop over the
// particles and one over the pairs in id order, on one thread (the engine's
// first way), bit for bit: the parallel terms and the ordered additions
// (id_order_sum.hpp) change no bit of any trace.
void expect_sums_of_one_loop_in_id_order(const Simulation& sim) {
  const Particles& p = sim.particles();
  const PeriodicBox& box = sim.box();
  const Vec3 g = sim.gravity();
  Energies want;
  double vx = 0.0, z = 0.0;
  const std::vector<std::size_t> index_by_id = p.index_by_id();
  for (std::size_t i : index_by_id) {
    if (p.is_fixed(i)) continue;
    const double m = p.mass[i];
    want.kinetic_translational += 0.5 * m * p.velocity[i].squaredNorm();
    want.kinetic_rotational += 0.5 * p.moment_of_inertia(i) * p.angular_velocity[i].squaredNorm();
    const double x_unwrapped = p.position[i].x() + p.image_x[i] * box.length_x;
    want.gravitational -= m * (p.position[i].z() * g.z() + x_unwrapped * g.x());
    vx += p.velocity[i].x();
    z += p.position[i].z();
  }
  const NeighbourList& list = sim.neighbour_list();
  std::size_t touching = 0;
  with_law(sim.parameters().contact, [&](const auto& law) {
    list.for_each_pair_by_ids(index_by_id, [&](std::size_t k) {
      const PairConstants c = list.constants_of(k, p);
      const double delta = 0.5 * (c.diameter_first + c.diameter_second) -
                           box.separation(p.position[list.first[k]], p.position[list.second[k]]).norm();
      if (delta <= 0.0) return;
      ++touching;
      const double* u = list.keeps_history() ? list.tangential_displacement[k].data() : nullptr;
      want.elastic += law.elastic_energy(delta, c.effective_diameter, u);
    });
  });
  ASSERT_GT(touching, p.mobile_count() / 2);
  const Energies got = sim.energies();
  EXPECT_EQ(got.kinetic_translational, want.kinetic_translational);
  EXPECT_EQ(got.kinetic_rotational, want.kinetic_rotational);
  EXPECT_EQ(got.gravitational, want.gravitational);
  EXPECT_EQ(got.elastic, want.elastic);
  const PileSummary summary = summarize(sim);
  const auto n = static_cast<double>(p.mobile_count());
  EXPECT_EQ(summary.mean_velocity_x, vx / n);
  EXPECT_EQ(summary.height, 2.0 * (z / n - sim.base_surface()));
}

// A depth profile's frame is the same, bin by bin and bit for bit, on any
// thread count and from the saved state (another storage order): each bin
// sums its terms in id order whichever thread owns it (depth_profile.cpp).
// One thread is the one loop over the particles, and one over the pairs.
void expect_the_same_profile_on_any_thread_count(const Simulation& start) {
  const auto frame_of = [](const Simulation& s) {
    DepthProfiler profiler(ProfileSpec{.bin_width = 0.37, .window = 2, .every = 1}, s);
    profiler.sample(s);
    profiler.sample(s);
    return profiler.take_frame();
  };
  const auto columns = [](const ProfileFrame& f) {
    std::vector<const std::vector<double>*> c = {
        &f.z,           &f.particle_count, &f.volume_fraction, &f.velocity_x,
        &f.velocity_y,  &f.velocity_z,     &f.spin_x,          &f.spin_y,
        &f.spin_z,      &f.temperature_x,  &f.temperature_y,   &f.temperature_z,
        &f.temperature, &f.strain_rate};
    for (int k = 0; k < kStressComponents; ++k) {
      c.push_back(&f.stress_kinetic[k]);
      c.push_back(&f.stress_contact[k]);
    }
    return c;
  };
  // One step on from `start`, so that a restored run (whose forces are
  // taken as saved, its pairs' results not) has evaluated its pairs too.
  omp_set_num_threads(1);
  Simulation sim = start;
  sim.step();
  const ProfileFrame one = frame_of(sim);
  std::size_t filled = 0, stressed = 0;
  for (std::size_t b = 0; b < one.bins(); ++b) {
    filled += one.particle_count[b] > 0.0;
    stressed += one.stress_contact[kZZ][b] != 0.0;
  }
  ASSERT_GT(filled, 10u);
  ASSERT_GT(stressed, 10u);
  std::vector<std::pair<std::string, ProfileFrame>> others;
  for (int threads : {2, 3}) {
    omp_set_num_threads(threads);
    others.emplace_back(std::to_string(threads) + " threads", frame_of(sim));
  }
  omp_set_num_threads(2);
  Simulation restored = Simulation::restore(start.state());
  restored.step();
  others.emplace_back("the saved state on 2 threads", frame_of(restored));
  for (const auto& [name, other] : others) {
    const auto a = columns(one), b = columns(other);
    for (std::size_t c = 0; c < a.size(); ++c) EXPECT_EQ(*a[c], *b[c]) << name << ", column " << c;
  }
}

struct ThreadCase {
  const char* name;
  Accuracy accuracy;
  ContactLaw law;
  double mu;
  double polydispersity;
};

class Threads : public ::testing::TestWithParam<ThreadCase> {};

TEST_P(Threads, TrajectoryIsBitIdenticalForAnyThreadCountAndFromTheSavedState) {
  SceneSpec spec;
  spec.engine.contact.law = GetParam().law;
  spec.engine.contact.mu = GetParam().mu;
  spec.engine = with_accuracy(spec.engine, GetParam().accuracy);
  spec.length_x = 16.0;
  spec.length_y = 10.0;
  spec.pile_count = 2500;  // above kParallelMinimum in every loop
  spec.tilt_deg = 28.0;
  spec.polydispersity = GetParam().polydispersity;
  omp_set_num_threads(1);
  Simulation start = build_scene(spec);
  start.run(5000);  // flowing

  std::vector<Simulation> runs;
  for (int threads : {1, 2, 3}) {
    omp_set_num_threads(threads);
    Simulation sim = start;
    sim.run(3000);
    runs.push_back(std::move(sim));
  }
  // From the saved state (on two threads): the same particles, by id (a
  // restored run may store them in another order).
  omp_set_num_threads(2);
  Simulation restored = Simulation::restore(start.state());
  restored.run(3000);
  testing::expect_same_by_id(runs[0].particles(), restored.particles());
  for (int threads : {1, 2, 3}) {
    omp_set_num_threads(threads);
    SCOPED_TRACE(::testing::Message() << threads << " threads");
    expect_sums_of_one_loop_in_id_order(runs[0]);
  }
  expect_the_same_profile_on_any_thread_count(runs[0]);
  omp_set_num_threads(omp_get_num_procs());
  ASSERT_GT(runs[0].neighbour_list().build_count(), start.neighbour_list().build_count() + 2);
  for (std::size_t r = 1; r < runs.size(); ++r) {
    const Particles& a = runs[0].particles();
    const Particles& b = runs[r].particles();
    ASSERT_EQ(a.id, b.id);  // same storage order: the sort does not depend on threads either
    for (std::size_t i = 0; i < a.size(); ++i) {
      ASSERT_EQ(a.position[i], b.position[i]) << "particle " << a.id[i] << ", run " << r;
      ASSERT_EQ(a.velocity[i], b.velocity[i]) << "particle " << a.id[i] << ", run " << r;
      ASSERT_EQ(a.angular_velocity[i], b.angular_velocity[i]) << "particle " << a.id[i] << ", run " << r;
      ASSERT_EQ(a.force[i], b.force[i]) << "particle " << a.id[i] << ", run " << r;
      ASSERT_EQ(a.torque[i], b.torque[i]) << "particle " << a.id[i] << ", run " << r;
    }
  }
}
INSTANTIATE_TEST_SUITE_P(
    Cases, Threads,
    ::testing::Values(ThreadCase{"paper", Accuracy::paper, ContactLaw::hertz, 0.5, 0.05},
                      ThreadCase{"balanced", Accuracy::balanced, ContactLaw::hertz, 0.5, 0.05},
                      ThreadCase{"fast", Accuracy::fast, ContactLaw::hertz, 0.5, 0.05},
                      ThreadCase{"LinearMonodisperse", Accuracy::paper, ContactLaw::linear, 0.5, 0.0},
                      ThreadCase{"Frictionless", Accuracy::paper, ContactLaw::hertz, 0.0, 0.05}),
    [](const auto& c) { return std::string(c.param.name); });

// chuted advances each run on a thread of its own, and each opens its own
// OpenMP team: two runs built and stepped at once on two such threads end
// with the bits of the same run stepped alone (on two OpenMP threads). Under
// ThreadSanitizer this is also the case that crashed clang's OpenMP runtime
// in a named critical section of the contact loop (RELIABILITY.md).
TEST(Threads, RunsOnThreadsOfTheirOwnGiveTheBitsOfOneRunAlone) {
  SceneSpec spec;
  spec.engine = with_accuracy(spec.engine, Accuracy::fast);
  spec.length_x = 16.0;
  spec.length_y = 10.0;
  spec.pile_count = 2500;  // above kParallelMinimum in every loop
  spec.tilt_deg = 28.0;
  constexpr std::int64_t kSteps = 300;
  // Each thread builds its run too, so that the process's first parallel
  // regions are opened by both at once, as in a freshly started chuted.
  std::vector<std::optional<Simulation>> runs(2);
  std::vector<std::thread> threads;
  for (std::optional<Simulation>& run : runs)
    threads.emplace_back([&run, &spec] {
      omp_set_num_threads(1);  // this thread's own setting: two teams of one, no core oversubscribed
      run.emplace(build_scene(spec));
      run->run(kSteps);
    });
  for (std::thread& thread : threads) thread.join();
  omp_set_num_threads(2);
  Simulation alone = build_scene(spec);
  alone.run(kSteps);
  omp_set_num_threads(omp_get_num_procs());
  for (const std::optional<Simulation>& run : runs) {
    ASSERT_EQ(alone.particles().id, run->particles().id);  // the same storage order too
    testing::expect_same_by_id(alone.particles(), run->particles());
  }
}
#else
TEST(Threads, BuiltWithoutOpenMP) { GTEST_SKIP() << "no OpenMP: the engine runs on one thread"; }
#endif

}  // namespace
}  // namespace chute
