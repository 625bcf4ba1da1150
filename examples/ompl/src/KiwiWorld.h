// The demo's world, shared by the RRT* demo and the test: a round kiwi base
// among circular obstacles in a walled rectangle.
#ifndef KIWI_WORLD_H
#define KIWI_WORLD_H

#include "kiwi/KiwiStateSpace.h"

#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

namespace kiwi
{
    /// A circular obstacle (metres).
    struct Circle
    {
        double x, y, r;
    };

    /// A disc-shaped robot of radius `robotRadius` in [0, width] x [0, height].
    struct World
    {
        double width = 4.0, height = 4.0;
        double robotRadius = 0.15;
        std::vector<Circle> obstacles;

        /// Distance from the robot's footprint centred at (x, y) to the nearest
        /// obstacle or wall (negative when overlapping). Heading-free: the base is round.
        double clearance(double x, double y) const
        {
            double c = std::min({x - robotRadius, width - robotRadius - x, y - robotRadius,
                                 height - robotRadius - y});
            for (const auto &o : obstacles)
                c = std::min(c, std::hypot(x - o.x, y - o.y) - o.r - robotRadius);
            return c;
        }

        /// The demo's obstacles: a wall of posts across the middle with a gap,
        /// and two posts near the goal.
        static World demo()
        {
            World w;
            for (double x : {0.3, 0.7, 1.1, 1.5, 1.9, 2.3})
                w.obstacles.push_back({x, 2.0, 0.22});
            w.obstacles.push_back({2.6, 3.1, 0.3});
            w.obstacles.push_back({3.4, 2.6, 0.25});
            return w;
        }
    };

    /// Valid when the footprint, inflated by `margin`, touches nothing.
    class WorldChecker : public ompl::base::StateValidityChecker
    {
    public:
        WorldChecker(const ompl::base::SpaceInformationPtr &si, World world, double margin)
          : ompl::base::StateValidityChecker(si), world_(std::move(world)), margin_(margin)
        {
            specs_.clearanceComputationType = ompl::base::StateValidityCheckerSpecs::EXACT;
        }

        bool isValid(const ompl::base::State *s) const override
        {
            return clearance(s) > margin_;
        }

        double clearance(const ompl::base::State *s) const override
        {
            const auto *st = s->as<ompl::base::SE2StateSpace::StateType>();
            return world_.clearance(st->getX(), st->getY());
        }

    private:
        World world_;
        double margin_;
    };

    /// Everything a planner needs, for one robot and one world.
    struct Problem
    {
        World world;
        std::shared_ptr<KiwiStateSpace> space;
        ompl::base::SpaceInformationPtr si;
        ompl::base::ProblemDefinitionPtr pdef;
        double resolution;  // seconds between motion-check samples
    };

    /// The demo problem: a base with centre-to-wheel distance 0.1 m and rim
    /// speed 0.5 m/s crossing the world from (0.5, 0.5, 0) to (3.5, 3.5, pi/2).
    /// Motions are checked every `resolution` seconds with the footprint
    /// inflated by the farthest the centre can move in half a step, so a
    /// motion that passes is collision-free in continuous time.
    inline Problem makeProblem(double resolution = 0.05)
    {
        Problem p;
        p.world = World::demo();
        p.resolution = resolution;
        p.space = std::make_shared<KiwiStateSpace>(0.1, 0.5);
        ompl::base::RealVectorBounds bounds(2);
        bounds.setLow(0, 0.0);
        bounds.setHigh(0, p.world.width);
        bounds.setLow(1, 0.0);
        bounds.setHigh(1, p.world.height);
        p.space->setBounds(bounds);
        p.si = std::make_shared<ompl::base::SpaceInformation>(p.space);
        const double margin = MAX_CENTRE_SPEED * p.space->rimSpeed() * resolution / 2.0;
        p.si->setStateValidityChecker(std::make_shared<WorldChecker>(p.si, p.world, margin));
        p.si->setMotionValidator(std::make_shared<KiwiMotionValidator>(p.si, resolution));
        p.si->setup();

        ompl::base::ScopedState<KiwiStateSpace> start(p.space), goal(p.space);
        start->setXY(0.5, 0.5);
        start->setYaw(0.0);
        goal->setXY(3.5, 3.5);
        goal->setYaw(M_PI / 2.0);
        p.pdef = std::make_shared<ompl::base::ProblemDefinition>(p.si);
        p.pdef->setStartAndGoalStates(start, goal);
        // Path length in this space is the sum of exact optimal times.
        p.pdef->setOptimizationObjective(std::make_shared<ompl::base::PathLengthOptimizationObjective>(p.si));
        return p;
    }
}  // namespace kiwi

#endif
