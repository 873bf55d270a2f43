package dbhg.spy;

import static org.junit.Assert.assertEquals;
import static org.junit.Assert.assertFalse;
import static org.junit.Assert.assertNotEquals;
import static org.junit.Assert.assertNull;
import static org.junit.Assert.assertTrue;

import dbhg.ubf_hierarchy_t;
import dbhg.ubf_status_t;
import java.util.Arrays;
import org.junit.Test;

public class HierarchyTrackerTest {
  private static ubf_status_t deliverStatus(ubf_hierarchy_t h, long tick) {
    return Messages.status(h, tick, new float[] {3, 0, 0, 3},
        new boolean[] {true, true, true, true}, new int[] {3, 3, -1, -1}, new int[] {0, 0});
  }

  @Test
  public void followsHierarchySwapsAsTheStatusDoes() {
    HierarchyCache cache = new HierarchyCache(8);
    HierarchyTracker t = new HierarchyTracker(cache);
    assertNull(t.snapshot());
    ubf_hierarchy_t findGet = Messages.findGet(41);
    ubf_hierarchy_t deliver = Messages.deliver(42);
    cache.add(findGet);
    cache.add(deliver);
    t.onStatus(Messages.findGetStatus(findGet, 10));
    HierarchyModel first = t.snapshot();
    assertEquals("Find/Get", first.hierarchyName);
    assertEquals("LaserApproachTarget", first.winners.get(0));
    t.onStatus(deliverStatus(deliver, 11));
    HierarchyModel second = t.snapshot();
    assertTrue(second.known);
    assertEquals(Arrays.asList("root", "LaserAroundObstacle", "SonarAroundObstacle", "GoToXYT"),
        Arrays.asList(second.nodes.get(0).name, second.nodes.get(1).name,
            second.nodes.get(2).name, second.nodes.get(3).name));
    assertEquals("GoToXYT", second.winners.get(0));
    t.onStatus(deliverStatus(deliver, 12));
    assertEquals(Arrays.asList("Find/Get", "Deliver"), t.history());
  }

  @Test
  public void aHierarchyArrivingAfterItsStatusIsPickedUp() {
    HierarchyCache cache = new HierarchyCache(8);
    HierarchyTracker t = new HierarchyTracker(cache);
    ubf_hierarchy_t deliver = Messages.deliver(42);
    t.onStatus(deliverStatus(deliver, 1));
    assertFalse(t.snapshot().known);
    long before = t.version();
    cache.add(deliver);
    assertNotEquals(before, t.version());
    assertTrue(t.snapshot().known);
  }

  @Test
  public void theCacheKeepsTheNewestAndSkipsAllStopRequests() {
    HierarchyCache cache = new HierarchyCache(2);
    cache.add(Messages.deliver(1));
    cache.add(Messages.deliver(2));
    cache.add(Messages.deliver(1));  // a resend: now the newest
    cache.add(Messages.deliver(3));
    assertEquals(2, cache.size());
    assertNull(cache.get(2));
    assertEquals(1, cache.get(1).hierarchy_id);
    ubf_hierarchy_t clear = Messages.deliver(4);
    clear.clear = true;
    long v = cache.version();
    cache.add(clear);
    assertNull(cache.get(4));
    assertEquals(v, cache.version());
  }
}
