#include "sequencer/status_fit.h"

#include <algorithm>
#include <string>

namespace dbhg::sequencer {

std::size_t FitStatus(std::size_t budget, std::size_t history, dbhg::dbhg_status_t* msg) {
  auto& items = msg->items;
  auto& keys = msg->input_reject_key;
  auto& totals = msg->input_reject_total;
  // lcm-gen's size (and encoder) follow the counts: keep them those of the vectors.
  auto size = [&] {
    for (dbhg::dbhg_item_t& item : items) {
      item.behavior_count = static_cast<std::int16_t>(item.behaviors.size());
      item.ordering_count = static_cast<std::int16_t>(item.ordering.size());
      item.explanation_count = static_cast<std::int16_t>(item.explanation.size());
    }
    msg->item_count = static_cast<std::int16_t>(items.size());
    msg->input_reject_count = static_cast<std::int16_t>(keys.size());
    return static_cast<std::size_t>(msg->getEncodedSize());
  };
  history = std::min(history, items.size());
  int omitted = 0;
  // 1. The oldest finished items.
  while (size() > budget && history > 0) {
    items.erase(items.begin());
    --history;
    ++omitted;
  }
  // 2. Explanation lines, the last item's last lines first.
  for (auto it = items.rbegin(); it != items.rend() && size() > budget; ++it) {
    while (size() > budget && !it->explanation.empty()) it->explanation.pop_back();
  }
  // 3. Input-reject keys: the last but one folds into the omitted key at the end.
  while (size() > budget && keys.size() > 1) {
    if (keys.back() != kRejectsOmittedKey) {
      keys.back() = kRejectsOmittedKey;
      continue;
    }
    const std::size_t k = keys.size() - 2;
    totals.back() += totals[k];
    keys.erase(keys.begin() + static_cast<std::ptrdiff_t>(k));
    totals.erase(totals.begin() + static_cast<std::ptrdiff_t>(k));
  }
  // 4. The queued items' plans (arbiter, behaviors, orderings), the tail first: the item, its
  // op_id and status stay, so an OP in flight is still shown (docs/CONTRACTS.md).
  for (std::size_t i = items.size(); i > history + 1 && size() > budget; --i) {
    dbhg::dbhg_item_t& item = items[i - 1];
    item.arbiter.clear();
    item.behaviors.clear();
    item.ordering.clear();
  }
  // 5. The queue's tail; the current item (the first after the history) stays.
  while (size() > budget && items.size() > history + 1) {
    items.pop_back();
    ++omitted;
  }
  msg->items_omitted = static_cast<std::int16_t>(omitted);
  return size();
}

}  // namespace dbhg::sequencer
