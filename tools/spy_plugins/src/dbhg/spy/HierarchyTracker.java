package dbhg.spy;

import dbhg.ubf_status_t;
import java.util.ArrayList;
import java.util.Collections;
import java.util.List;

/**
 * The latest UBF_STATUS of one channel paired with the cached UBF_HIERARCHY it names, so the view
 * follows hierarchy swaps as the status does; also the hierarchies that ran, in order.
 */
public final class HierarchyTracker {
  /** The hierarchies that ran, as the history line shows them. */
  public static final int HISTORY = 8;

  private final HierarchyCache cache;
  private ubf_status_t status;
  private long statusVersion;
  private final List<String> history = new ArrayList<>();
  private long lastId = Long.MIN_VALUE;

  public HierarchyTracker(HierarchyCache cache) {
    this.cache = cache;
  }

  public synchronized void onStatus(ubf_status_t s) {
    if (s == null) return;
    status = s;
    statusVersion++;
    if (s.hierarchy_id != lastId) {
      lastId = s.hierarchy_id;
      history.add(s.hierarchy_id == 0 ? "AllStop" : Vocabulary.text(s.hierarchy_name));
      if (history.size() > HISTORY) history.remove(0);
    }
  }

  /** Changes whenever a status or a hierarchy arrives. */
  public synchronized long version() {
    return statusVersion + cache.version();  // both only grow
  }

  /** The model of the latest status, or null before the first one. */
  public synchronized HierarchyModel snapshot() {
    if (status == null) return null;
    return HierarchyModel.of(cache.get(status.hierarchy_id), status);
  }

  /** Names of the hierarchies that ran since this tracker started, oldest first. */
  public synchronized List<String> history() {
    return Collections.unmodifiableList(new ArrayList<>(history));
  }
}
