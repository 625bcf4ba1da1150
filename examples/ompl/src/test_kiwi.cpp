// Tests of KiwiStateSpace, KiwiMotionValidator and an RRT* plan:
//  1. OMPL's sanityChecks() pass with the default flags;
//  2. distance, the two interpolate overloads and the symmetry flags agree
//     with each other and with omnisynth_solve on seeded random pairs;
//  3. the motion validator rejects a motion through an obstacle and accepts
//     a free one;
//  4. RRT* (seeded, bounded iterations) finds a path, and each consecutive pair
//     of its states is joined by an exact trajectory, solved here directly
//     through the C ABI, that starts and ends at those states and keeps the
//     real (uninflated) footprint clear of obstacles at a resolution 20 times
//     finer than the planner's.
#include "KiwiWorld.h"

#include <ompl/base/ScopedState.h>
#include <ompl/geometric/PathGeometric.h>
#include "kiwi/KiwiRRTstar.h"
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>

namespace
{
    int passed = 0, failed = 0;

#define CHECK(cond)                                                                 \
    do                                                                              \
    {                                                                               \
        if (cond)                                                                   \
            passed++;                                                               \
        else                                                                        \
        {                                                                           \
            failed++;                                                               \
            std::fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond); \
        }                                                                           \
    } while (0)

    /// Pose agreement (metres, radians with wrapping).
    bool near(double x0, double y0, double t0, double x1, double y1, double t1, double tol)
    {
        return std::fabs(x0 - x1) < tol && std::fabs(y0 - y1) < tol &&
               std::fabs(std::remainder(t0 - t1, 2.0 * M_PI)) < tol;
    }

    using SE2 = ompl::base::SE2StateSpace::StateType;

    /// Two SE(2) states within `tol` in every coordinate (heading wrapped).
    bool samePose(const ompl::base::State *a, const ompl::base::State *b, double tol)
    {
        const auto *p = a->as<SE2>(), *q = b->as<SE2>();
        return near(p->getX(), p->getY(), p->getYaw(), q->getX(), q->getY(), q->getYaw(), tol + 1e-300) ||
               (tol == 0.0 && p->getX() == q->getX() && p->getY() == q->getY() && p->getYaw() == q->getYaw());
    }

    void testSanity(const kiwi::Problem &p)
    {
        auto t0 = std::chrono::steady_clock::now();
        try
        {
            p.space->sanityChecks();
            CHECK(true);
        }
        catch (const std::exception &e)
        {
            std::fprintf(stderr, "sanityChecks: %s\n", e.what());
            CHECK(false);
        }
        double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::printf("sanityChecks passed in %.1f s\n", s);
    }

    void testSpace(const kiwi::Problem &p)
    {
        const auto &space = *p.space;
        ompl::base::StateSamplerPtr sampler = space.allocStateSampler();
        ompl::base::State *a = space.allocState(), *b = space.allocState(), *m = space.allocState(),
                          *n = space.allocState(), *c = space.allocState();
        const double L = space.wheelDistance(), V = space.rimSpeed();
        for (int i = 0; i < 40; ++i)
        {
            sampler->sampleUniform(a);
            sampler->sampleUniform(b);
            const double dab = space.distance(a, b), dba = space.distance(b, a);
            CHECK(dab == dba);
            CHECK(dab > 0.0 && dab <= space.getMaximumExtent());
            // The same time as the C ABI's solver, in physical units.
            const auto *sa = a->as<SE2>(), *sb = b->as<SE2>();
            omnisynth_trajectory *t = nullptr;
            CHECK(omnisynth_solve({sa->getX() / L, sa->getY() / L, sa->getYaw()},
                                  {sb->getX() / L, sb->getY() / L, sb->getYaw()}, &t) == OMNISYNTH_OK);
            CHECK(std::fabs(omnisynth_trajectory_time(t) * L / V - dab) < 1e-9 * (1.0 + dab));
            omnisynth_trajectory_free(t);
            for (double f : {0.25, 0.5, 0.9})
            {
                space.interpolate(a, b, f, m);
                space.interpolate(b, a, 1.0 - f, n);
                // hasSymmetricInterpolate (up to the rounding of f * T against T - (1 - f) * T).
                CHECK(samePose(m, n, 1e-9));
                // Bellman: the interpolated state splits the optimal time.
                const double dam = space.distance(a, m), dmb = space.distance(m, b);
                const bool split = std::fabs(dam - f * dab) < 1e-6 && std::fabs(dmb - (1.0 - f) * dab) < 1e-6;
                CHECK(split);
                if (!split)
                    std::fprintf(stderr, "  (%.17g, %.17g, %.17g) -> (%.17g, %.17g, %.17g): T = %.12g, f = %g, T(a, m) = %.12g, T(m, b) = %.12g\n",
                                 sa->getX(), sa->getY(), sa->getYaw(), sb->getX(), sb->getY(), sb->getYaw(), dab, f, dam, dmb);
                bool first = true;
                kiwi::KiwiPath path;
                space.interpolate(a, b, f, first, path, c);
                CHECK(!first && samePose(c, m, 0.0));
                space.interpolate(a, b, 1.0 - f, first, path, c);  // reuses the cached path
                space.interpolate(a, b, 1.0 - f, n);
                CHECK(samePose(c, n, 0.0));
            }
            space.interpolate(a, b, 0.0, m);
            CHECK(space.equalStates(a, m));
            space.interpolate(a, b, 1.0, m);
            CHECK(space.equalStates(b, m));
            CHECK(space.satisfiesBounds(a));
            // The path's own end is the goal to within the solver's 1e-7.
            const kiwi::KiwiPath path = space.path(a, b);
            const omnisynth_pose end = path.poseAt(path.time());
            CHECK(near(end.x, end.y, end.theta, sb->getX(), sb->getY(), sb->getYaw(), 1e-6));
        }
        CHECK(space.distance(a, a) == 0.0);
        // NaN states are refused with an exception, not a wrong number.
        a->as<SE2>()->setX(std::nan(""));
        bool threw = false;
        try
        {
            (void)space.distance(a, b);
        }
        catch (const ompl::Exception &)
        {
            threw = true;
        }
        CHECK(threw);
        for (auto *s : {a, b, m, n, c}) space.freeState(s);
    }

    void testMotionValidator(const kiwi::Problem &p)
    {
        ompl::base::ScopedState<kiwi::KiwiStateSpace> a(p.space), b(p.space), free1(p.space);
        a->setXY(1.0, 1.0);
        a->setYaw(0.0);
        b->setXY(1.0, 3.0);  // straight through the wall of posts at y = 2
        b->setYaw(0.0);
        free1->setXY(3.0, 1.0);
        free1->setYaw(1.0);
        CHECK(p.si->isValid(a.get()) && p.si->isValid(b.get()) && p.si->isValid(free1.get()));
        CHECK(!p.si->checkMotion(a.get(), b.get()));
        ompl::base::State *last = p.si->allocState();
        std::pair<ompl::base::State *, double> lastValid(last, -1.0);
        CHECK(!p.si->getMotionValidator()->checkMotion(a.get(), b.get(), lastValid));
        CHECK(lastValid.second > 0.0 && lastValid.second < 1.0);
        CHECK(p.si->isValid(last));
        p.si->freeState(last);
        CHECK(p.si->checkMotion(a.get(), free1.get()));
    }

    void testPlan(kiwi::Problem &p)
    {
        auto planner = std::make_shared<kiwi::KiwiRRTstar>(p.si);
        planner->setRange(2.0);
        planner->setGoalBias(0.2);
        planner->setProblemDefinition(p.pdef);
        planner->setup();
        // Bounded by iterations (reproducible: the termination condition is
        // evaluated once per RRT* iteration), with a wall-clock backstop: at
        // least minIterations, then until the planner holds a solution (its best
        // cost is finite; OMPL adds it to the problem only at the end), at most
        // maxIterations (the first solution's iteration depends on which of
        // several equally fast optimal trajectories the solver returns).
        const unsigned int minIterations = 400, maxIterations = 1200;
        unsigned int iterations = 0;
        auto pdef = p.pdef;
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(4);
        ompl::base::PlannerTerminationCondition ptc([&] {
            ++iterations;
            return (iterations >= minIterations && std::isfinite(planner->bestCost().value())) ||
                   iterations >= maxIterations ||
                   std::chrono::steady_clock::now() > deadline;
        });
        auto t0 = std::chrono::steady_clock::now();
        planner->solve(ptc);
        const double planning = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        CHECK(pdef->hasExactSolution());
        if (!pdef->hasExactSolution())
        {
            std::printf("RRT*: no solution after %u iterations, %.1f s, %lu exact solves\n", iterations, planning,
                        p.space->solves());
            return;
        }
        auto path = pdef->getSolutionPath()->as<ompl::geometric::PathGeometric>();
        CHECK(path->getStateCount() >= 2);
        const double L = p.space->wheelDistance(), V = p.space->rimSpeed();
        const double fine = p.resolution / 20.0;  // seconds
        double total = 0.0, minClearance = INFINITY;
        for (std::size_t i = 0; i + 1 < path->getStateCount(); ++i)
        {
            const auto *s = path->getState(i)->as<SE2>(), *g = path->getState(i + 1)->as<SE2>();
            omnisynth_trajectory *t = nullptr;
            CHECK(omnisynth_solve({s->getX() / L, s->getY() / L, s->getYaw()},
                                  {g->getX() / L, g->getY() / L, g->getYaw()}, &t) == OMNISYNTH_OK);
            if (t == nullptr) continue;
            const double T = omnisynth_trajectory_time(t);  // model units
            total += T * L / V;
            omnisynth_pose q;
            CHECK(omnisynth_trajectory_sample(t, 0.0, &q) == OMNISYNTH_OK);
            CHECK(near(q.x * L, q.y * L, q.theta, s->getX(), s->getY(), s->getYaw(), 1e-9));
            CHECK(omnisynth_trajectory_sample(t, T, &q) == OMNISYNTH_OK);
            CHECK(near(q.x * L, q.y * L, q.theta, g->getX(), g->getY(), g->getYaw(), 1e-6));
            const double step = fine * V / L;  // model time per fine step
            const int steps = static_cast<int>(std::ceil(T / step));
            bool clear = true;
            for (int k = 0; k <= steps; ++k)
            {
                omnisynth_trajectory_sample(t, std::fmin(T, k * step), &q);
                const double c = p.world.clearance(q.x * L, q.y * L);
                minClearance = std::fmin(minClearance, c);
                clear = clear && c > 0.0;
            }
            CHECK(clear);
            omnisynth_trajectory_free(t);
        }
        const double cost = path->cost(pdef->getOptimizationObjective()).value();
        CHECK(std::fabs(cost - total) < 1e-6 * (1.0 + total));
        // Never faster than the direct optimum from start to goal.
        const double direct = p.space->distance(path->getState(0), path->getState(path->getStateCount() - 1));
        CHECK(total >= direct - 1e-9);
        std::printf("RRT*: %u iterations in %.1f s, %lu exact solves; path of %zu states, "
                    "optimal time %.3f s (direct, ignoring obstacles: %.3f s), min clearance %.4f m\n",
                    iterations, planning, p.space->solves(), path->getStateCount(), total, direct,
                    minClearance);
    }
}  // namespace

int main()
{
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    ompl::RNG::setSeed(42);
    kiwi::Problem p = kiwi::makeProblem();
    try
    {
        testSanity(p);
        testSpace(p);
        testMotionValidator(p);
        testPlan(p);
    }
    catch (const std::exception &e)
    {
        std::fprintf(stderr, "uncaught exception: %s\n", e.what());
        failed++;
    }
    std::printf("%d passed, %d failed\n", passed, failed);
    return failed == 0 ? 0 : 1;
}
