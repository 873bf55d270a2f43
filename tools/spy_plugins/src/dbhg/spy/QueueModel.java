package dbhg.spy;

import dbhg.dbhg_item_t;
import dbhg.dbhg_status_t;
import java.util.ArrayList;
import java.util.Arrays;
import java.util.Collections;
import java.util.List;
import java.util.Locale;

/**
 * What the queue view shows, built from one DBHG_STATUS: the executive's state, the resources
 * available, and every dispatch item with its status, plan (behaviors, arbiter, orderings) and
 * the explanation of a failure. Pure data: no Swing, no bus.
 */
public final class QueueModel {
  /** One dispatch item: one OP, one hierarchy. */
  public static final class Item {
    public final long opId;
    public final String name;
    public final String status;
    public final long hierarchyId;
    public final String arbiter;
    public final List<String> behaviors;
    public final List<String> ordering;
    public final List<String> explanation;
    /** The item the executive works on now. */
    public final boolean current;

    Item(dbhg_item_t m, long currentOpId) {
      opId = m.op_id;
      name = m.name == null ? "" : m.name;
      status = Vocabulary.itemStatus(m.status);
      hierarchyId = m.hierarchy_id;
      arbiter = m.arbiter == null ? "" : m.arbiter;
      behaviors = strings(m.behaviors, m.behavior_count);
      ordering = strings(m.ordering, m.ordering_count);
      explanation = strings(m.explanation, m.explanation_count);
      current = m.op_id == currentOpId && currentOpId >= 0;
    }

    public boolean failed() {
      return status.equals("FAILED") || status.equals("PLAN_FAILED");
    }
  }

  public final long utimeUs;
  /** The status's header sequence number (which message this model shows). */
  public final long seq;
  public final String executiveState;
  public final long currentOpId;
  public final long hierarchyId;
  public final long lastCompletedOpId;
  public final long lastFailedOpId;
  public final String policy;
  public final double chargePct;
  public final List<String> available;
  public final List<Item> items;
  /** What the executive does now, in one sentence. */
  public final String summary;

  private QueueModel(dbhg_status_t s) {
    utimeUs = s.header == null ? 0 : s.header.utime;
    seq = s.header == null ? 0 : s.header.seq;
    executiveState = Vocabulary.executiveState(s.executive_state);
    currentOpId = s.current_op_id;
    hierarchyId = s.hierarchy_id;
    lastCompletedOpId = s.last_completed_op_id;
    lastFailedOpId = s.last_failed_op_id;
    policy = Vocabulary.policy(s.policy);
    chargePct = s.charge_pct;
    available = strings(s.available_data, s.available_count);
    List<Item> list = new ArrayList<>();
    int n = HierarchyModel.count(s.item_count, HierarchyModel.length(s.items));
    for (int i = 0; i < n; i++) list.add(new Item(s.items[i], s.current_op_id));
    items = Collections.unmodifiableList(list);
    summary = summarize();
  }

  public static QueueModel of(dbhg_status_t status) {
    if (status == null) throw new IllegalArgumentException("no DBHG_STATUS");
    return new QueueModel(status);
  }

  /** The item of that OP id, or null. */
  public Item item(long opId) {
    for (Item it : items) {
      if (it.opId == opId) return it;
    }
    return null;
  }

  public Item current() {
    return item(currentOpId);
  }

  private String summarize() {
    Item cur = current();
    String what = cur == null ? "" : " OP " + cur.opId + " " + cur.name;
    switch (executiveState) {
      case "IDLE":
        return "Idle: no OP to work on.";
      case "SWITCHING_ON":
        return "Switching on devices for" + what + ", waiting for their first data.";
      case "DISPATCHING":
        return "Dispatching" + what + ": waiting for the controller to echo hierarchy "
            + hierarchyId + ".";
      case "RUNNING":
        return "Running" + what + " under hierarchy " + hierarchyId + ".";
      case "ALL_STOP":
        Item failed = item(lastFailedOpId);
        return "AllStop after a failure" + (failed == null ? "" : " of OP " + failed.opId + " "
            + failed.name) + ": waiting for a new OP or a resource change.";
      default:
        return executiveState + what + ".";
    }
  }

  /** The charge as the view prints it. */
  public String charge() {
    return Double.isNaN(chargePct) ? "?" : String.format(Locale.ROOT, "%.1f %%", chargePct);
  }

  private static List<String> strings(String[] values, int declared) {
    int n = HierarchyModel.count(declared, HierarchyModel.length(values));
    if (n == 0) return Collections.emptyList();
    List<String> out = new ArrayList<>(Arrays.asList(values).subList(0, n));
    out.replaceAll(v -> v == null ? "" : v);
    return Collections.unmodifiableList(out);
  }
}
