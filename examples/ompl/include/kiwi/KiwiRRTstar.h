// KiwiRRTstar: OMPL's RRT* whose nearest-neighbour structure ranks tree nodes
// by the embedded table's interpolated optimal time (tens of nanoseconds)
// instead of KiwiStateSpace::distance (the exact time, about a millisecond).
//
// Only the neighbour search changes: steering, motion checks and every edge
// cost still go through the space (si->distance, the exact optimal time), so
// the tree's and the solution's costs are exact sums of optimal times. The
// table is within a few per cent of the exact time, so the neighbours found
// are those an exact search would find up to near-ties.
#ifndef KIWI_RRTSTAR_H
#define KIWI_RRTSTAR_H

#include "kiwi/KiwiStateSpace.h"

#include <ompl/datastructures/NearestNeighborsLinear.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>

namespace kiwi
{
    class KiwiRRTstar : public ompl::geometric::RRTstar
    {
    public:
        explicit KiwiRRTstar(const ompl::base::SpaceInformationPtr &si) : ompl::geometric::RRTstar(si)
        {
            setName("KiwiRRTstar");
            space_ = dynamic_cast<const KiwiStateSpace *>(si->getStateSpace().get());
            if (space_ == nullptr)
                throw ompl::Exception("KiwiRRTstar", "the state space is not a KiwiStateSpace");
            // A linear scan: at tens of nanoseconds a query, it is exact for
            // the estimate, and the estimate need not satisfy the triangle
            // inequality that GNAT relies on.
            nn_ = std::make_shared<ompl::NearestNeighborsLinear<Motion *>>();
        }

        void setup() override
        {
            ompl::geometric::RRTstar::setup();
            nn_->setDistanceFunction(
                [this](const Motion *a, const Motion *b) { return space_->estimate(a->state, b->state); });
        }

    private:
        const KiwiStateSpace *space_;
    };
}  // namespace kiwi

#endif
