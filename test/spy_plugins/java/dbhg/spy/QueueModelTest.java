package dbhg.spy;

import static org.junit.Assert.assertEquals;
import static org.junit.Assert.assertFalse;
import static org.junit.Assert.assertTrue;

import dbhg.dbhg_item_t;
import dbhg.dbhg_status_t;
import java.util.Arrays;
import java.util.Collections;
import org.junit.Test;

public class QueueModelTest {
  static dbhg_status_t collecting() {
    dbhg_item_t findGet = Messages.item(1, "Find/Get", dbhg_item_t.COMPLETE, 41, "utility_fusion",
        new String[] {"LaserApproachTarget", "Grab"}, new String[] {"LaserApproachTarget<Grab"},
        new String[0]);
    dbhg_item_t deliver = Messages.item(2, "Deliver", dbhg_item_t.RUNNING, 42,
        "highest_activation", new String[] {"LaserAroundObstacle", "GoToXYT"}, new String[0],
        new String[0]);
    dbhg_item_t drop = Messages.item(3, "Drop", dbhg_item_t.QUEUED, 0, "", new String[0],
        new String[0], new String[0]);
    dbhg_status_t s = Messages.queue(dbhg_status_t.EXEC_RUNNING, 2, 42,
        new String[] {"position", "odometry", "sonar", "laser"}, findGet, deliver, drop);
    s.last_completed_op_id = 1;
    return s;
  }

  @Test
  public void itemsWithStatusPlanAndTheCurrentOne() {
    QueueModel m = QueueModel.of(collecting());
    assertEquals("RUNNING", m.executiveState);
    assertEquals(3, m.items.size());
    QueueModel.Item deliver = m.current();
    assertEquals("Deliver", deliver.name);
    assertTrue(deliver.current);
    assertEquals("RUNNING", deliver.status);
    assertEquals(42, deliver.hierarchyId);
    assertEquals("highest_activation", deliver.arbiter);
    assertEquals(Arrays.asList("LaserAroundObstacle", "GoToXYT"), deliver.behaviors);
    QueueModel.Item findGet = m.item(1);
    assertEquals("COMPLETE", findGet.status);
    assertFalse(findGet.current);
    assertEquals(Arrays.asList("LaserApproachTarget<Grab"), findGet.ordering);
    assertEquals("QUEUED", m.item(3).status);
    assertEquals("Running OP 2 Deliver under hierarchy 42.", m.summary);
    assertEquals(Arrays.asList("position", "odometry", "sonar", "laser"), m.available);
    assertEquals("87.3 %", m.charge());
    assertEquals("none", m.policy);
    assertEquals(1, m.lastCompletedOpId);
  }

  @Test
  public void aFailureCarriesItsExplanation() {
    dbhg_item_t failed = Messages.item(5, "Deliver", dbhg_item_t.PLAN_FAILED, 0, "",
        new String[0], new String[0],
        new String[] {"no viable achiever for AVOID_OBSTACLE_TARGET",
          "LaserAroundObstacle left out: lacks laser"});
    dbhg_status_t s = Messages.queue(dbhg_status_t.EXEC_ALL_STOP, -1, 0,
        new String[] {"position", "odometry"}, failed);
    s.last_failed_op_id = 5;
    s.policy = 1;
    QueueModel m = QueueModel.of(s);
    QueueModel.Item it = m.item(5);
    assertTrue(it.failed());
    assertEquals(2, it.explanation.size());
    assertEquals("LaserAroundObstacle left out: lacks laser", it.explanation.get(1));
    assertEquals("AllStop after a failure of OP 5 Deliver: waiting for a new OP or a resource "
        + "change.", m.summary);
    assertEquals("strict", m.policy);
    assertEquals(null, m.current());
  }

  @Test
  public void countsAreClampedToTheArrays() {
    dbhg_status_t s = collecting();
    s.item_count = 10;
    s.available_count = -1;
    s.items[0].behavior_count = 9;
    s.items[0].name = null;
    QueueModel m = QueueModel.of(s);
    assertEquals(3, m.items.size());
    assertEquals(Collections.emptyList(), m.available);
    assertEquals(2, m.items.get(0).behaviors.size());
    assertEquals("", m.items.get(0).name);
  }
}
