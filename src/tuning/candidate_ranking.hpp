#pragma once

#include <optional>
#include <vector>

#include "ballplate/tuning/gain_tuner.hpp"

// Internal to the tuner: which of the designs it measured is better.
namespace ballplate::tuning {

/// Asked for the fastest, tuned gains must not make either step slower than the gains in use
/// do, give or take this share (settling times are sampled every 10 ms and vary by seed).
inline constexpr double kNoSlowerShare = 0.05;
/// On the check's own seeds the bar is the gains in use exactly: a worst seed's settling time
/// jumps when the ball grazes the 5 mm band, so the 5 % is kept for noise the check never saw.
inline constexpr double kCheckedNoSlowerShare = 0.0;

/// Whether a figure is there and no worse (lower or equal) than another that may be missing.
bool noWorse(const std::optional<double>& mine, const std::optional<double>& theirs);
/// Whether a candidate kept the ball and has every figure the shortlist scores.
bool complete(const Candidate& c);
/// Each step no slower on its worst seed and on its median seed (on one seed: the same).
bool noSlowerThan(const Performance& p, const Performance& q, double share = kNoSlowerShare);
/// The plain step alone no slower on its worst seed and on its median seed.
bool plainNoSlowerThan(const Performance& p, const Performance& q, double share = kNoSlowerShare);
/// Whether a complete candidate is no worse than `current` on step, push and hold.
bool anyBeats(const std::vector<Candidate>& candidates, const Candidate& current);
/// The complete candidates best first: those no worse than `current` on step, push and hold
/// ahead of the rest, each group by score (push settling and hold against the lot's best).
/// With `noSlower`, only those no slower than `current` on either step count.
std::vector<Candidate> ranked(const std::vector<Candidate>& candidates, const Candidate& current,
                              bool noSlower);

}  // namespace ballplate::tuning
