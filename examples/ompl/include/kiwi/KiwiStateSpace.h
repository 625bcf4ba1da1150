// KiwiStateSpace: OMPL's SE(2) with the exact time-optimal metric of a
// three-omniwheel ("kiwi") base, computed by omnisynth through its C ABI.
//
// distance(a, b)      = the exact optimal time from a to b, in seconds
// interpolate(a,b,t)  = the pose at fraction t of that optimal trajectory's time
//
// Both come from one trajectory (omnisynth_table_solve on the embedded table:
// the exact optimum of omnisynth_solve, re-solved from the candidates of the
// goal's table cell), so they agree by Bellman's principle: a sub-path of an
// optimal path is optimal, hence distance(a, interpolate(a, b, t)) = t * distance(a, b).
#ifndef KIWI_STATE_SPACE_H
#define KIWI_STATE_SPACE_H

#include <ompl/base/MotionValidator.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/SE2StateSpace.h>

#include <array>
#include <memory>
#include <mutex>
#include <vector>

#include "omnisynth.h"

namespace kiwi
{
    /// The largest speed of the robot's centre, in units of the rim speed:
    /// the centre velocity is (2/3) * sum_i v_i * e_i with unit wheel directions
    /// e_i at 120 degrees and |v_i| <= 1; its norm peaks at a vertex such as
    /// (1, 1, -1), where it is (2/3) * |-2 e_3| = 4/3.
    constexpr double MAX_CENTRE_SPEED = 4.0 / 3.0;

    /// An exact optimal trajectory between two states, in the physical units
    /// of the space that made it. Cheap to copy (the trajectory is shared).
    class KiwiPath
    {
    public:
        KiwiPath() = default;

        /// Optimal time from the path's `from` to its `to`, seconds.
        double time() const { return time_; }

        /// The pose at time `seconds` along the path from `from` (clamped).
        /// Positions in metres, heading unwrapped.
        omnisynth_pose poseAt(double seconds) const;

        /// The underlying trajectory in model units (NULL for a zero-length path).
        /// It runs from `to` to `from` when `reversed()` is true.
        const omnisynth_trajectory *trajectory() const { return traj_.get(); }

        /// True when the stored trajectory runs from `to` back to `from`.
        bool reversed() const { return reversed_; }

    private:
        friend class KiwiStateSpace;
        std::shared_ptr<omnisynth_trajectory> traj_;
        bool reversed_ = false;
        double time_ = 0.0;        // seconds
        double modelTime_ = 0.0;   // model units
        double length_ = 1.0;      // metres per model unit (wheel distance)
        omnisynth_pose from_{0.0, 0.0, 0.0};  // model units
        omnisynth_pose to_{0.0, 0.0, 0.0};    // model units
    };

    /// SE(2) whose distance is the exact optimal travel time of a kiwi base
    /// with centre-to-wheel distance `wheelDistance` (m) and rim-speed bound
    /// `rimSpeed` (m/s).
    class KiwiStateSpace : public ompl::base::SE2StateSpace
    {
    public:
        explicit KiwiStateSpace(double wheelDistance = 1.0, double rimSpeed = 1.0);

        /// Exact optimal time from `a` to `b`, seconds. Symmetric (time reversal).
        double distance(const ompl::base::State *a, const ompl::base::State *b) const override;

        /// A fast estimate of distance(a, b): the embedded table's interpolated
        /// optimal time (tens of nanoseconds; within a few per cent of the
        /// exact time inside the table's extent, exact beyond it). Symmetric.
        /// For nearest-neighbour searches (KiwiRRTstar); not a metric.
        double estimate(const ompl::base::State *a, const ompl::base::State *b) const;

        /// The state at fraction `t` of the optimal trajectory's time.
        void interpolate(const ompl::base::State *from, const ompl::base::State *to, double t,
                         ompl::base::State *state) const override;

        /// Cached interpolation: on `firstTime` the optimal trajectory is solved
        /// into `path` (and `firstTime` cleared); later calls reuse it.
        void interpolate(const ompl::base::State *from, const ompl::base::State *to, double t,
                         bool &firstTime, KiwiPath &path, ompl::base::State *state) const;

        /// The state at fraction `t` of a path solved before.
        void interpolate(const KiwiPath &path, double t, ompl::base::State *state) const;

        /// The exact optimal path from `from` to `to`; throws ompl::Exception
        /// when the solver refuses the pair (NaN coordinates, too far).
        KiwiPath path(const ompl::base::State *from, const ompl::base::State *to) const;

        /// True: the optimal time is a metric on SE(2) (zero only on equal
        /// states, symmetric by time reversal, and the triangle inequality
        /// holds because concatenated trajectories are trajectories).
        bool isMetricSpace() const override { return true; }

        /// True: T(a, b) = T(b, a) (the reversed trajectory with negated
        /// controls is admissible), and the solver is run on one canonical
        /// order of each pair, so the two numbers are bitwise equal.
        bool hasSymmetricDistance() const override { return true; }

        /// True: interpolate(a, b, t) and interpolate(b, a, 1 - t) sample the
        /// same trajectory (the canonical order of the pair), so they agree.
        bool hasSymmetricInterpolate() const override { return true; }

        /// An upper bound on distance within the bounds: translate (speed at
        /// least the rim speed in every direction) then spin (at most pi).
        double getMaximumExtent() const override;

        /// OMPL's checks at OMPL's default tolerances, all flags but
        /// STATESPACE_INTERPOLATION, whose "continued interpolation" case
        /// assumes unique optimal paths; it is replaced by a check that the
        /// continued state lies on an optimal path (see the .cpp).
        void sanityChecks() const override;

        double wheelDistance() const { return length_; }
        double rimSpeed() const { return speed_; }

        /// Solver calls made so far (cache misses), for reporting.
        unsigned long solves() const;

    private:
        struct CacheEntry
        {
            std::array<double, 6> key{};
            KiwiPath path;
            bool used = false;
        };

        omnisynth_pose toModel(const ompl::base::State *s) const;
        void setFromPose(const omnisynth_pose &p, ompl::base::State *state) const;

        double length_;
        double speed_;
        const omnisynth_table *table_ = nullptr;
        mutable std::mutex mutex_;
        mutable std::vector<CacheEntry> cache_;
        mutable unsigned long solves_ = 0;
    };

    /// Checks a motion by sampling its exact optimal trajectory every
    /// `resolution` seconds (and at its end) with the space information's
    /// state validity checker. Continuous safety follows when the checker
    /// inflates the footprint by MAX_CENTRE_SPEED * rimSpeed * resolution / 2.
    class KiwiMotionValidator : public ompl::base::MotionValidator
    {
    public:
        KiwiMotionValidator(const ompl::base::SpaceInformationPtr &si, double resolution);

        bool checkMotion(const ompl::base::State *s1, const ompl::base::State *s2) const override;
        bool checkMotion(const ompl::base::State *s1, const ompl::base::State *s2,
                         std::pair<ompl::base::State *, double> &lastValid) const override;

        double resolution() const { return resolution_; }

    private:
        const KiwiStateSpace *space_;
        double resolution_;
    };
}  // namespace kiwi

#endif
