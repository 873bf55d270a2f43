#include "core/arbiters/arbiters.h"

#include <new>

namespace dbhg::core {
namespace {

// Per control, the acting child that `better(a, b)` (a strictly better than b) ranks first;
// the earlier child keeps a tie because only a strictly better one replaces it.
template <class Better>
void PerControl(const IFixedVector<Candidate>& candidates, Selection* selection, Better better) {
  for (int c = 0; c < kControlCount; ++c) {
    const ControlMask bit = Bit(static_cast<Control>(c));
    int best = -1;
    for (int i = 0; i < static_cast<int>(candidates.size()); ++i) {
      const Candidate& k = candidates[i];
      if (k.vote <= 0.0 || (k.set & bit) == 0) continue;
      if (best < 0 || better(k, candidates[best])) best = i;
    }
    selection->child[c] = best;
    if (best >= 0 && candidates[best].vote > selection->vote) {
      selection->vote = candidates[best].vote;
    }
  }
}

}  // namespace

void HighestActivationArbiter::DoArbitrate(const IFixedVector<Candidate>& candidates,
                                           Selection* selection) noexcept {
  int best = -1;
  for (int i = 0; i < static_cast<int>(candidates.size()); ++i) {
    const Candidate& k = candidates[i];
    if (k.vote <= 0.0) continue;
    if (best < 0) {
      best = i;
      continue;
    }
    const Candidate& b = candidates[best];
    if (k.rank > b.rank || (k.rank == b.rank && k.vote > b.vote)) best = i;
  }
  if (best < 0) return;
  selection->TakeAll(best, candidates[best]);
  selection->vote = candidates[best].vote;
}

void UtilityFusionArbiter::DoArbitrate(const IFixedVector<Candidate>& candidates,
                                       Selection* selection) noexcept {
  PerControl(candidates, selection,
             [](const Candidate& a, const Candidate& b) { return a.vote > b.vote; });
}

void PriorityArbiter::DoArbitrate(const IFixedVector<Candidate>& candidates,
                                  Selection* selection) noexcept {
  PerControl(candidates, selection,
             [](const Candidate& a, const Candidate& b) { return a.rank > b.rank; });
}

double MonteCarloArbiter::NextUniform() noexcept {
  // SplitMix64 (Steele, Lea, Flood 2014): one 64-bit state, full period, good equidistribution.
  state_ += 0x9E3779B97F4A7C15ULL;
  std::uint64_t z = state_;
  z = (z ^ (z >> 30U)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27U)) * 0x94D049BB133111EBULL;
  z ^= z >> 31U;
  return static_cast<double>(z >> 11U) * 0x1.0p-53;
}

void MonteCarloArbiter::DoArbitrate(const IFixedVector<Candidate>& candidates,
                                    Selection* selection) noexcept {
  double total = 0.0;
  int last = -1;
  for (int i = 0; i < static_cast<int>(candidates.size()); ++i) {
    if (candidates[i].vote > 0.0) {
      total += candidates[i].vote;
      last = i;
    }
  }
  if (last < 0) return;
  const double draw = NextUniform() * total;
  double cumulative = 0.0;
  int chosen = last;  // rounding can leave the draw just past the sum: the last acting child
  for (int i = 0; i < static_cast<int>(candidates.size()); ++i) {
    if (candidates[i].vote <= 0.0) continue;
    cumulative += candidates[i].vote;
    if (draw < cumulative) {
      chosen = i;
      break;
    }
  }
  selection->TakeAll(chosen, candidates[chosen]);
  selection->vote = candidates[chosen].vote;
}

Arbiter* ConstructArbiter(ArbiterKind kind, std::uint64_t seed, void* memory) noexcept {
  switch (kind) {
    case ArbiterKind::kHighestActivation:
      return ::new (memory) HighestActivationArbiter();
    case ArbiterKind::kUtilityFusion:
      return ::new (memory) UtilityFusionArbiter();
    case ArbiterKind::kPriority:
      return ::new (memory) PriorityArbiter();
    case ArbiterKind::kMonteCarlo:
      return ::new (memory) MonteCarloArbiter(seed);
  }
  return ::new (memory) HighestActivationArbiter();
}

}  // namespace dbhg::core
