// KiwiStateSpace and KiwiMotionValidator (see include/kiwi/KiwiStateSpace.h).
#include "kiwi/KiwiStateSpace.h"

#include <ompl/util/Exception.h>

#include <cfloat>
#include <cmath>
#include <cstring>
#include <string>

namespace kiwi
{
    namespace
    {
        /// Entries in the direct-mapped cache of solved pairs (a power of two).
        /// Planners ask for the same pair several times in a row (distance,
        /// then the motion check, then interpolation), so a small cache
        /// removes most repeated solves.
        constexpr std::size_t CACHE_SIZE = 1u << 14;

        /// Random pairs in KiwiStateSpace::sanityChecks' own interpolation
        /// checks (OMPL's own loops use magic::TEST_STATE_COUNT = 1000; each
        /// pair here costs several solves).
        constexpr unsigned int SANITY_SAMPLES = 200;

        double wrapAngle(double a)
        {
            double w = std::remainder(a, 2.0 * M_PI);  // in [-pi, pi]
            return w;
        }

        bool lexLess(const omnisynth_pose &a, const omnisynth_pose &b)
        {
            if (a.x != b.x) return a.x < b.x;
            if (a.y != b.y) return a.y < b.y;
            return a.theta < b.theta;
        }

        std::size_t hashKey(const std::array<double, 6> &k)
        {
            std::uint64_t h = 0x9e3779b97f4a7c15ull;
            for (double v : k)
            {
                std::uint64_t bits;
                std::memcpy(&bits, &v, sizeof bits);
                h ^= bits + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
                h *= 0xbf58476d1ce4e5b9ull;
            }
            return static_cast<std::size_t>(h ^ (h >> 31));
        }

        [[noreturn]] void fail(const char *what)
        {
            throw ompl::Exception("KiwiStateSpace", std::string(what) + ": " + omnisynth_last_error());
        }
    }  // namespace

    omnisynth_pose KiwiPath::poseAt(double seconds) const
    {
        double f = time_ > 0.0 ? seconds / time_ : 0.0;
        f = std::fmin(1.0, std::fmax(0.0, f));
        omnisynth_pose p = from_;
        if (traj_)
        {
            double tau = f * modelTime_;
            if (reversed_) tau = modelTime_ - tau;
            if (omnisynth_trajectory_sample(traj_.get(), tau, &p) != OMNISYNTH_OK)
                fail("omnisynth_trajectory_sample");
        }
        p.x *= length_;
        p.y *= length_;
        return p;
    }

    KiwiStateSpace::KiwiStateSpace(double wheelDistance, double rimSpeed)
      : length_(wheelDistance), speed_(rimSpeed), cache_(CACHE_SIZE)
    {
        if (!(wheelDistance > 0.0) || !(rimSpeed > 0.0) || !std::isfinite(wheelDistance) ||
            !std::isfinite(rimSpeed))
            throw ompl::Exception("KiwiStateSpace", "wheel distance and rim speed must be positive");
        table_ = omnisynth_table_embedded();
        if (table_ == nullptr) fail("omnisynth_table_embedded");
        setName("Kiwi" + getName());
    }

    omnisynth_pose KiwiStateSpace::toModel(const ompl::base::State *s) const
    {
        const auto *st = s->as<StateType>();
        return omnisynth_pose{st->getX() / length_, st->getY() / length_, st->getYaw()};
    }

    void KiwiStateSpace::setFromPose(const omnisynth_pose &p, ompl::base::State *state) const
    {
        auto *st = state->as<StateType>();
        st->setXY(p.x, p.y);
        st->setYaw(wrapAngle(p.theta));
    }

    KiwiPath KiwiStateSpace::path(const ompl::base::State *from, const ompl::base::State *to) const
    {
        const omnisynth_pose a = toModel(from), b = toModel(to);
        KiwiPath path;
        path.length_ = length_;
        path.from_ = a;
        path.to_ = b;
        if (a.x == b.x && a.y == b.y && a.theta == b.theta) return path;
        // One canonical order per unordered pair: distance and interpolation
        // are then exactly symmetric, and both orders share a cache entry.
        const bool reversed = lexLess(b, a);
        const omnisynth_pose &s = reversed ? b : a, &g = reversed ? a : b;
        const std::array<double, 6> key{s.x, s.y, s.theta, g.x, g.y, g.theta};
        CacheEntry &slot = cache_[hashKey(key) & (CACHE_SIZE - 1)];
        {
            std::lock_guard<std::mutex> lock(mutex_);
            if (slot.used && slot.key == key)
            {
                path.traj_ = slot.path.traj_;
                path.modelTime_ = slot.path.modelTime_;
            }
        }
        if (!path.traj_)
        {
            // One solve: T(s, g) = T(g, s), and the library's solver now
            // answers both orders of a pair alike (it falls back to a goal's
            // time reversal where its own search finds nothing; the pairs
            // that once differed are regression goals in tests/facts.rs).
            // The table-seeded solve returns omnisynth_solve's optimum (to
            // 1e-9 relative): inside the table's extent it solves only the
            // candidates of the goal's cell, outside it is the full solver.
            omnisynth_trajectory *raw = nullptr;
            if (omnisynth_table_solve(table_, s, g, &raw) != OMNISYNTH_OK) fail("omnisynth_table_solve");
            path.traj_ = std::shared_ptr<omnisynth_trajectory>(raw, omnisynth_trajectory_free);
            path.modelTime_ = omnisynth_trajectory_time(raw);
            std::lock_guard<std::mutex> lock(mutex_);
            solves_ += 1;
            slot.key = key;
            slot.path = path;
            slot.used = true;
        }
        // The stored trajectory runs s -> g.
        path.reversed_ = reversed;
        path.time_ = path.modelTime_ * length_ / speed_;
        return path;
    }

    double KiwiStateSpace::distance(const ompl::base::State *a, const ompl::base::State *b) const
    {
        return path(a, b).time();
    }

    double KiwiStateSpace::estimate(const ompl::base::State *a, const ompl::base::State *b) const
    {
        omnisynth_pose p = toModel(a), q = toModel(b);
        if (lexLess(q, p)) std::swap(p, q);
        double cost = 0.0;
        if (omnisynth_table_cost(table_, &p, &q, 1, &cost) != OMNISYNTH_OK) fail("omnisynth_table_cost");
        return cost * length_ / speed_;
    }

    void KiwiStateSpace::interpolate(const KiwiPath &path, double t, ompl::base::State *state) const
    {
        omnisynth_pose p;
        if (t <= 0.0)
            p = omnisynth_pose{path.from_.x * length_, path.from_.y * length_, path.from_.theta};
        else if (t >= 1.0)
            p = omnisynth_pose{path.to_.x * length_, path.to_.y * length_, path.to_.theta};
        else
            p = path.poseAt(t * path.time());
        setFromPose(p, state);
    }

    void KiwiStateSpace::interpolate(const ompl::base::State *from, const ompl::base::State *to, double t,
                                     ompl::base::State *state) const
    {
        bool firstTime = true;
        KiwiPath p;
        interpolate(from, to, t, firstTime, p, state);
    }

    void KiwiStateSpace::interpolate(const ompl::base::State *from, const ompl::base::State *to, double t,
                                     bool &firstTime, KiwiPath &path, ompl::base::State *state) const
    {
        // The ends are copied exactly (`state` may alias `from` or `to`).
        if (t <= 0.0)
        {
            if (state != from) copyState(state, from);
            return;
        }
        if (t >= 1.0)
        {
            if (state != to) copyState(state, to);
            return;
        }
        if (firstTime)
        {
            path = this->path(from, to);
            firstTime = false;
        }
        interpolate(path, t, state);
    }

    double KiwiStateSpace::getMaximumExtent() const
    {
        const auto &b = getBounds();
        const double dx = b.high[0] - b.low[0], dy = b.high[1] - b.low[1];
        return std::hypot(dx, dy) / speed_ + M_PI * length_ / speed_;
    }

    void KiwiStateSpace::sanityChecks() const
    {
        // OMPL's checks with its default tolerances (zero = DBL_EPSILON,
        // eps = FLT_EPSILON) and every flag but STATESPACE_INTERPOLATION: its
        // "continued interpolation" case asks interpolate(mid, b, 0.5) to be
        // the very state interpolate(a, b, 0.75), which needs the optimal
        // path from mid to b to be unique. Time-optimal kiwi paths are not
        // always unique (equal-time alternatives exist), so the check is
        // replaced below by what does hold: the state lies on *an* optimal
        // path, 3/4 of the way. The interpolation ends are checked as OMPL does.
        const double eps = FLT_EPSILON;
        ompl::base::StateSpace::sanityChecks(DBL_EPSILON, eps, ~0u & ~STATESPACE_INTERPOLATION);
        ompl::base::StateSamplerPtr sampler = allocStateSampler();
        ompl::base::State *s1 = allocState(), *s2 = allocState(), *s3 = allocState();
        auto bad = [&](const std::string &what) {
            freeState(s1);
            freeState(s2);
            freeState(s3);
            throw ompl::Exception("KiwiStateSpace::sanityChecks", what);
        };
        for (unsigned int i = 0; i < SANITY_SAMPLES; ++i)
        {
            sampler->sampleUniform(s1);
            sampler->sampleUniform(s2);
            interpolate(s1, s2, 0.0, s3);
            if (distance(s1, s3) > eps) bad("interpolation at 0 moved the start");
            interpolate(s1, s2, 1.0, s3);
            if (distance(s2, s3) > eps) bad("interpolation at 1 missed the end");
            const double d = distance(s1, s2);
            interpolate(s1, s2, 0.5, s3);
            interpolate(s3, s2, 0.5, s3);  // overlapping arguments
            const double d13 = distance(s1, s3), d32 = distance(s3, s2);
            if (std::fabs(d13 + d32 - d) > eps || std::fabs(d13 - 0.75 * d) > eps)
                bad("continued interpolation left the optimal path (" + std::to_string(d13) + " + " +
                    std::to_string(d32) + " vs " + std::to_string(d) + ")");
        }
        freeState(s1);
        freeState(s2);
        freeState(s3);
    }

    unsigned long KiwiStateSpace::solves() const
    {
        std::lock_guard<std::mutex> lock(mutex_);
        return solves_;
    }

    KiwiMotionValidator::KiwiMotionValidator(const ompl::base::SpaceInformationPtr &si, double resolution)
      : ompl::base::MotionValidator(si)
      , space_(dynamic_cast<const KiwiStateSpace *>(si->getStateSpace().get()))
      , resolution_(resolution)
    {
        if (space_ == nullptr)
            throw ompl::Exception("KiwiMotionValidator", "the state space is not a KiwiStateSpace");
        if (!(resolution > 0.0) || !std::isfinite(resolution))
            throw ompl::Exception("KiwiMotionValidator", "the resolution must be a positive time");
    }

    bool KiwiMotionValidator::checkMotion(const ompl::base::State *s1, const ompl::base::State *s2) const
    {
        std::pair<ompl::base::State *, double> unused(nullptr, 0.0);
        return checkMotion(s1, s2, unused);
    }

    bool KiwiMotionValidator::checkMotion(const ompl::base::State *s1, const ompl::base::State *s2,
                                          std::pair<ompl::base::State *, double> &lastValid) const
    {
        // OMPL's convention: s1 is known to be valid.
        KiwiPath path;
        try
        {
            path = space_->path(s1, s2);
        }
        catch (const ompl::Exception &)
        {
            lastValid.second = 0.0;
            if (lastValid.first != nullptr) space_->copyState(lastValid.first, s1);
            invalid_++;
            return false;
        }
        const unsigned int n =
            std::max(1u, static_cast<unsigned int>(std::ceil(path.time() / resolution_)));
        ompl::base::State *probe = si_->allocState();
        bool ok = true;
        unsigned int k = 1;
        for (; k <= n; ++k)
        {
            if (k == n)
                ok = si_->isValid(s2);
            else
            {
                space_->interpolate(path, static_cast<double>(k) / n, probe);
                ok = si_->isValid(probe);
            }
            if (!ok) break;
        }
        if (!ok)
        {
            lastValid.second = static_cast<double>(k - 1) / n;
            if (lastValid.first != nullptr) space_->interpolate(path, lastValid.second, lastValid.first);
            invalid_++;
        }
        else
            valid_++;
        si_->freeState(probe);
        return ok;
    }
}  // namespace kiwi
