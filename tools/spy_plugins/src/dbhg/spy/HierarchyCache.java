package dbhg.spy;

import dbhg.ubf_hierarchy_t;
import java.util.LinkedHashMap;
import java.util.Map;

/**
 * The UBF_HIERARCHY messages seen on the bus, by hierarchy id, newest kept. The sequencer sends a
 * hierarchy only until the controller echoes its id, so the plugins start listening when
 * lcm-spy starts (it instantiates them then) and look hierarchies up here when a status names
 * one. Thread-safe: LCM's thread adds, Swing's reads.
 */
public final class HierarchyCache {
  private final int capacity;
  private final LinkedHashMap<Long, ubf_hierarchy_t> byId = new LinkedHashMap<>();
  private long version;

  public HierarchyCache(int capacity) {
    if (capacity < 1) throw new IllegalArgumentException("capacity must be at least 1");
    this.capacity = capacity;
  }

  /** Keeps `h` under its id (a resend replaces the copy); AllStop requests (clear) are not kept. */
  public synchronized void add(ubf_hierarchy_t h) {
    if (h == null || h.clear || h.hierarchy_id <= 0) return;
    byId.remove(h.hierarchy_id);  // re-inserted as the newest
    byId.put(h.hierarchy_id, h);
    while (byId.size() > capacity) {
      Map.Entry<Long, ubf_hierarchy_t> eldest = byId.entrySet().iterator().next();
      byId.remove(eldest.getKey());
    }
    version++;
  }

  public synchronized ubf_hierarchy_t get(long id) {
    return byId.get(id);
  }

  public synchronized int size() {
    return byId.size();
  }

  /** Changes whenever a hierarchy is added. */
  public synchronized long version() {
    return version;
  }
}
