// Plan a kiwi base through the demo world with OMPL's RRT* in the exact
// time-optimal metric and print the path's optimal time in seconds.
//
// usage: kiwi_rrtstar [SECONDS_OF_PLANNING]   (default 10; more rounds until a path is found)
#include "KiwiWorld.h"

#include <ompl/geometric/PathGeometric.h>
#include "kiwi/KiwiRRTstar.h"
#include <ompl/util/RandomNumbers.h>

#include <cstdio>
#include <cstdlib>

int main(int argc, char **argv)
{
    const double seconds = argc > 1 ? std::atof(argv[1]) : 10.0;
    ompl::RNG::setSeed(7);
    kiwi::Problem p = kiwi::makeProblem();
    auto planner = std::make_shared<kiwi::KiwiRRTstar>(p.si);
    planner->setRange(2.0);  // seconds of optimal motion per extension
    planner->setGoalBias(0.2);
    planner->setProblemDefinition(p.pdef);
    planner->setup();
    // Plan for `seconds`; without an exact solution yet, keep growing the
    // same tree for up to MAX_ROUNDS more rounds.
    constexpr int MAX_ROUNDS = 5;
    ompl::base::PlannerStatus status = planner->ompl::base::Planner::solve(seconds);
    double planned = seconds;
    for (int round = 0; round < MAX_ROUNDS && !p.pdef->hasExactSolution(); ++round)
    {
        status = planner->ompl::base::Planner::solve(seconds);
        planned += seconds;
    }
    if (!p.pdef->hasExactSolution())
    {
        std::printf("no exact solution after %.1f s of planning (%s)\n", planned, status.asString().c_str());
        return 1;
    }
    auto path = p.pdef->getSolutionPath()->as<ompl::geometric::PathGeometric>();
    double total = 0.0;
    std::printf("%-4s %9s %9s %9s %10s\n", "#", "x (m)", "y (m)", "theta", "edge (s)");
    for (std::size_t i = 0; i < path->getStateCount(); ++i)
    {
        const auto *s = path->getState(i)->as<ompl::base::SE2StateSpace::StateType>();
        const double edge = i == 0 ? 0.0 : p.space->distance(path->getState(i - 1), path->getState(i));
        total += edge;
        std::printf("%-4zu %9.3f %9.3f %9.3f %10.3f\n", i, s->getX(), s->getY(), s->getYaw(), edge);
    }
    std::printf("optimal time along the path: %.3f s (%zu states, %lu exact solves, %.1f s planning)\n", total,
                path->getStateCount(), p.space->solves(), planned);
    return 0;
}
