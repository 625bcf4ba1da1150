// kiwi_bench: KiwiStateSpace::distance (the table-seeded exact solve through
// the C ABI) against OMPL's own ReedsSheppStateSpace::distance and
// DubinsStateSpace::distance, and against plain omnisynth_solve, on the same
// seeded random pairs, in one run.
//
//   kiwi_bench [PAIRS] [ROUNDS]     (defaults 3000 and 3)
//
// Pairs: a start at the origin-centred square of side 20 and a goal whose
// offset is uniform in the disc of radius 11.5 (model units: L = V = 1, so
// seconds are model time), headings uniform. Every KiwiStateSpace::distance
// call is on a pair it has not seen (a fresh space each round, so its cache
// of solved pairs never hits): each is one solve. The variants run in
// alternate rounds; per call it prints the mean, p50, p90, p99 and max in
// microseconds.
#include "kiwi/KiwiStateSpace.h"

#include <ompl/base/spaces/DubinsStateSpace.h>
#include <ompl/base/spaces/ReedsSheppStateSpace.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace
{
    /// Radius of the disc the goals' offsets are drawn from (model units):
    /// inside the embedded table's extent of 12.
    constexpr double GOAL_RADIUS = 11.5;
    /// Half-side of the square the starts are drawn from.
    constexpr double START_HALF_SIDE = 10.0;

    /// SplitMix64, the workspace's seeded generator.
    struct Rng
    {
        std::uint64_t s;
        std::uint64_t next()
        {
            std::uint64_t z = (s += 0x9e3779b97f4a7c15ull);
            z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
            z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
            return z ^ (z >> 31);
        }
        double unit() { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }
    };

    struct Pair
    {
        double ax, ay, at, bx, by, bt;
    };

    std::vector<Pair> pairs(std::size_t n, std::uint64_t seed)
    {
        Rng rng{seed};
        std::vector<Pair> out;
        out.reserve(n);
        for (std::size_t i = 0; i < n; ++i)
        {
            Pair p;
            p.ax = START_HALF_SIDE * (2.0 * rng.unit() - 1.0);
            p.ay = START_HALF_SIDE * (2.0 * rng.unit() - 1.0);
            p.at = M_PI * (2.0 * rng.unit() - 1.0);
            const double r = GOAL_RADIUS * std::sqrt(rng.unit()), a = 2.0 * M_PI * rng.unit();
            p.bx = p.ax + r * std::cos(a);
            p.by = p.ay + r * std::sin(a);
            p.bt = M_PI * (2.0 * rng.unit() - 1.0);
            out.push_back(p);
        }
        return out;
    }

    /// Per-call times (seconds) of `dist` over the pairs, set into states of `space`.
    std::vector<double> timeDistance(const ompl::base::StateSpacePtr &space, const std::vector<Pair> &ps,
                                     double &checksum)
    {
        ompl::base::State *a = space->allocState(), *b = space->allocState();
        std::vector<double> t;
        t.reserve(ps.size());
        for (const Pair &p : ps)
        {
            auto *sa = a->as<ompl::base::SE2StateSpace::StateType>();
            auto *sb = b->as<ompl::base::SE2StateSpace::StateType>();
            sa->setXY(p.ax, p.ay);
            sa->setYaw(p.at);
            sb->setXY(p.bx, p.by);
            sb->setYaw(p.bt);
            const auto t0 = std::chrono::steady_clock::now();
            checksum += space->distance(a, b);
            t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        }
        space->freeState(a);
        space->freeState(b);
        return t;
    }

    std::vector<double> timePlainSolve(const std::vector<Pair> &ps, double &checksum)
    {
        std::vector<double> t;
        t.reserve(ps.size());
        for (const Pair &p : ps)
        {
            omnisynth_trajectory *traj = nullptr;
            const auto t0 = std::chrono::steady_clock::now();
            if (omnisynth_solve({p.ax, p.ay, p.at}, {p.bx, p.by, p.bt}, &traj) != OMNISYNTH_OK)
            {
                std::fprintf(stderr, "omnisynth_solve failed: %s\n", omnisynth_last_error());
                std::exit(1);
            }
            checksum += omnisynth_trajectory_time(traj);
            omnisynth_trajectory_free(traj);
            t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        }
        return t;
    }

    void report(const char *name, std::vector<double> v)
    {
        std::sort(v.begin(), v.end());
        const auto q = [&](double f) {
            return 1e6 * v[std::min(v.size() - 1, static_cast<std::size_t>(f * v.size()))];
        };
        double sum = 0.0;
        for (double x : v) sum += x;
        std::printf("  %-34s mean %8.3f  p50 %7.3f  p90 %7.3f  p99 %8.3f  max %9.1f us\n", name,
                    1e6 * sum / v.size(), q(0.5), q(0.9), q(0.99), q(1.0));
    }
}  // namespace

int main(int argc, char **argv)
{
    const std::size_t n = argc > 1 ? std::strtoul(argv[1], nullptr, 10) : 3000;
    const int rounds = argc > 2 ? std::atoi(argv[2]) : 3;
    if (n == 0 || rounds <= 0)
    {
        std::fprintf(stderr, "usage: kiwi_bench [PAIRS > 0] [ROUNDS > 0]\n");
        return 2;
    }
    auto rs = std::make_shared<ompl::base::ReedsSheppStateSpace>(1.0);
    auto dubins = std::make_shared<ompl::base::DubinsStateSpace>(1.0);
    std::vector<double> kiwi, rsT, dT, plain;
    double checksum = 0.0;
    unsigned long solves = 0;
    for (int r = 0; r < rounds; ++r)
    {
        const std::vector<Pair> ps = pairs(n, 0x0B3C0001ull + r);
        // A fresh space each round: every pair is a cache miss, one solve.
        auto space = std::make_shared<kiwi::KiwiStateSpace>(1.0, 1.0);
        auto k = timeDistance(space, ps, checksum);
        solves += space->solves();
        kiwi.insert(kiwi.end(), k.begin(), k.end());
        auto a = timeDistance(rs, ps, checksum);
        rsT.insert(rsT.end(), a.begin(), a.end());
        auto d = timeDistance(dubins, ps, checksum);
        dT.insert(dT.end(), d.begin(), d.end());
        auto p = timePlainSolve(ps, checksum);
        plain.insert(plain.end(), p.begin(), p.end());
    }
    std::printf("kiwi_bench: %zu pairs x %d rounds (goals within %.1f model units), per call:\n", n, rounds,
                GOAL_RADIUS);
    report("KiwiStateSpace::distance", kiwi);
    report("ReedsSheppStateSpace::distance", rsT);
    report("DubinsStateSpace::distance", dT);
    report("omnisynth_solve (no table)", plain);
    std::printf("  (%lu solves for %zu distance calls; checksum %.6f)\n", solves, kiwi.size(), checksum);
    return solves == kiwi.size() ? 0 : 1;
}
