package dbhg.spy;

import static org.hamcrest.CoreMatchers.containsString;
import static org.hamcrest.CoreMatchers.hasItem;
import static org.hamcrest.MatcherAssert.assertThat;
import static org.junit.Assert.assertEquals;
import static org.junit.Assert.assertFalse;
import static org.junit.Assert.assertTrue;

import dbhg.ubf_hierarchy_t;
import dbhg.ubf_node_t;
import dbhg.ubf_status_t;
import java.util.ArrayList;
import java.util.Arrays;
import java.util.List;
import org.junit.Test;

public class HierarchyModelTest {
  private static List<String> names(HierarchyModel m) {
    List<String> out = new ArrayList<>();
    for (HierarchyModel.Node n : m.nodes) out.add(n.name);
    return out;
  }

  @Test
  public void treeInDrawingOrderWithDepthTypeAndRank() {
    ubf_hierarchy_t h = Messages.findGet(41);
    HierarchyModel m = HierarchyModel.of(h, Messages.findGetStatus(h, 7));
    assertTrue(m.known);
    assertEquals("Find/Get", m.hierarchyName);
    assertEquals(41, m.hierarchyId);
    assertEquals(Arrays.asList("root", "group-1", "LaserApproachTarget", "SonarApproachTarget",
        "LaserCoverageExplore", "group-2", "Grab", "LocateTarget"), names(m));
    HierarchyModel.Node root = m.node("root");
    assertTrue(root.arbiter);
    assertTrue(root.described);
    assertEquals("utility_fusion", root.type);
    assertEquals(0, root.depth);
    HierarchyModel.Node grab = m.node("Grab");
    assertFalse(grab.arbiter);
    assertEquals("grab", grab.type);
    assertEquals(2, grab.depth);
    assertEquals(5, grab.parent);
    assertEquals(1, grab.rank);
    assertEquals(Arrays.asList("gripper"), grab.controls);
    assertEquals(Arrays.asList("velocity", "rotation_velocity"),
        m.node("LaserApproachTarget").controls);
    // Siblings: LaserCoverageExplore is the last child of group-1, group-2 the last of the root.
    assertTrue(m.node("LaserCoverageExplore").isLastSibling());
    assertFalse(m.node("SonarApproachTarget").isLastSibling());
    assertTrue(m.node("group-2").isLastSibling());
    assertEquals(Arrays.asList("color=yellow", "sensor=laser"),
        m.node("LaserApproachTarget").params);
    assertEquals(Arrays.asList("look_m=4", "max_speed_m_s=0.6"),
        m.node("LaserCoverageExplore").params);
  }

  @Test
  public void votesInDeclaredRangesAndWinnersPerControl() {
    ubf_hierarchy_t h = Messages.findGet(41);
    HierarchyModel m = HierarchyModel.of(h, Messages.findGetStatus(h, 7));
    HierarchyModel.Node sonar = m.node("SonarApproachTarget");
    assertEquals(4f, sonar.vote, 0f);
    assertEquals(0f, sonar.voteMin, 0f);
    assertEquals(5f, sonar.voteMax, 0f);
    assertEquals(Arrays.asList("LaserApproachTarget", "LaserApproachTarget", null, "LocateTarget"),
        m.winners);
    assertEquals(Arrays.asList("velocity", "rotation_velocity"),
        m.node("LaserApproachTarget").wins);
    assertEquals(Arrays.asList("camera"), m.node("LocateTarget").wins);
    assertTrue(m.node("Grab").wins.isEmpty());
    // The winning path runs through the arbiters above each winner.
    assertTrue(m.node("root").onWinningPath());
    assertTrue(m.node("group-1").onWinningPath());
    assertTrue(m.node("group-2").onWinningPath());
    assertFalse(m.node("SonarApproachTarget").onWinningPath());
  }

  @Test
  public void gatesShowEachTermWithTheConditionsValue() {
    ubf_hierarchy_t h = Messages.findGet(41);
    HierarchyModel m = HierarchyModel.of(h, Messages.findGetStatus(h, 7));
    HierarchyModel.Node grab = m.node("Grab");
    assertEquals(Boolean.FALSE, grab.gateOpen);
    assertEquals(2, grab.gates.size());
    HierarchyModel.Gate visible = grab.gates.get(0);
    assertEquals("target-visible", visible.condition);
    assertTrue(visible.required);
    assertEquals(HierarchyModel.Truth.FALSE, visible.current);
    assertFalse(visible.holds());
    HierarchyModel.Gate carrying = grab.gates.get(1);
    assertEquals("carrying", carrying.condition);
    assertFalse(carrying.required);
    assertTrue(carrying.holds());
    assertEquals(Arrays.asList(visible), grab.failingGates());
    assertEquals(Boolean.TRUE, m.node("LocateTarget").gateOpen);
  }

  @Test
  public void conditionsTrueFalseOrUnknown() {
    ubf_hierarchy_t h = Messages.findGet(41);
    ubf_status_t s = Messages.findGetStatus(h, 7);
    s.condition_value[2] = ubf_status_t.COND_UNKNOWN;
    s.condition_value[0] = ubf_status_t.COND_TRUE;
    HierarchyModel m = HierarchyModel.of(h, s);
    assertEquals(3, m.conditions.size());
    assertEquals("target-visible", m.conditions.get(0).name);
    assertEquals(HierarchyModel.Truth.TRUE, m.conditions.get(0).value);
    assertEquals(Arrays.asList("color=yellow"), m.conditions.get(0).params);
    assertEquals(HierarchyModel.Truth.FALSE, m.conditions.get(1).value);
    assertEquals(HierarchyModel.Truth.UNKNOWN, m.conditions.get(2).value);
    // The gate follows: target-visible now holds, so Grab's gate has no failing term.
    assertTrue(m.node("Grab").failingGates().isEmpty());
  }

  @Test
  public void explanationSaysWhoActsWhoWaitsAndWhoLoses() {
    ubf_hierarchy_t h = Messages.findGet(41);
    HierarchyModel m = HierarchyModel.of(h, Messages.findGetStatus(h, 7));
    assertThat(m.explanation, hasItem(
        "LaserApproachTarget sets velocity, rotation_velocity (rank 1, vote 6.00 in 0.00..6.00)"));
    assertThat(m.explanation,
        hasItem("LocateTarget sets camera (rank 1, vote 4.00 in 0.00..4.00)"));
    assertThat(m.explanation, hasItem("Nothing sets gripper."));
    assertThat(m.explanation, hasItem(
        "Grab waits for its gate: target-visible = true (is false)"));
    assertThat(m.explanation, hasItem("SonarApproachTarget (rank 1, vote 4.00) loses velocity to "
        + "LaserApproachTarget, rotation_velocity to LaserApproachTarget"));
  }

  @Test
  public void headerCountersAndTheLastRejection() {
    ubf_hierarchy_t h = Messages.findGet(41);
    ubf_status_t s = Messages.findGetStatus(h, 7);
    s.hierarchies_accepted = 3;
    s.hierarchies_rejected = 1;
    s.last_rejected_id = 40;
    s.reject_reason = ubf_status_t.REJECT_UNKNOWN_PREDICATE;
    s.reject_detail = Messages.name("no predicate 'foo'", 96);
    s.undecodable_messages = 2;
    s.rejected_messages = 5;
    s.data_mask = ubf_hierarchy_t.DATA_LASER | ubf_hierarchy_t.DATA_ODOMETRY;
    s.off_mask = ubf_hierarchy_t.DATA_SONAR;
    HierarchyModel m = HierarchyModel.of(h, s);
    assertEquals(7, m.tick);
    assertEquals(0.7, m.timeS(), 1e-9);
    assertTrue(m.lockstep);
    assertEquals("sim 0.700 s", m.time());
    s.mode = ubf_status_t.MODE_REALTIME;
    s.header.utime = 1_797_499_433_037_000L;  // CLOCK_REALTIME in real time
    assertEquals("09:23:53.037 UTC", HierarchyModel.of(h, s).time());
    assertEquals("RUNNING", m.state);
    assertEquals(3, m.accepted);
    assertEquals(1, m.rejected);
    assertEquals(40, m.lastRejectedId);
    assertEquals("unknown predicate", m.rejectReason);
    assertEquals("no predicate 'foo'", m.rejectDetail);
    assertEquals(2, m.undecodableMessages);
    assertEquals(5, m.rejectedMessages);
    assertEquals(Arrays.asList("odometry", "laser"), m.dataNeeded);
    assertEquals(Arrays.asList("sonar"), m.dataOff);
    assertThat(m.explanation, hasItem(
        "Last rejected hierarchy 40: unknown predicate (no predicate 'foo')"));
  }

  @Test
  public void staleStopIsExplained() {
    ubf_hierarchy_t h = Messages.deliver(9);
    ubf_status_t s = Messages.status(h, 3, new float[] {3, 0, 0, 3},
        new boolean[] {true, true, true, true}, new int[] {3, 3, -1, -1}, new int[] {0, 0});
    s.state = ubf_status_t.STATE_STALE_STOP;
    s.stale_mask = ubf_hierarchy_t.DATA_LASER;
    HierarchyModel m = HierarchyModel.of(h, s);
    assertEquals("STALE_STOP", m.state);
    assertEquals(Arrays.asList("laser"), m.dataStale);
    assertThat(m.explanation.get(0), containsString("(laser)"));
    assertThat(m.explanation, hasItem("LaserAroundObstacle votes 0: out of its context"));
  }

  @Test
  public void aStatusOfAnotherHierarchyIsNotPairedWithIt() {
    ubf_hierarchy_t findGet = Messages.findGet(41);
    ubf_hierarchy_t deliver = Messages.deliver(42);
    ubf_status_t s = Messages.status(deliver, 9, new float[] {3, 0, 0, 3},
        new boolean[] {true, true, true, true}, new int[] {3, 3, -1, -1}, new int[] {0, 0});
    HierarchyModel m = HierarchyModel.of(findGet, s);
    assertFalse(m.known);
    assertEquals("Deliver", m.hierarchyName);
    assertEquals(Arrays.asList("node 0", "node 1", "node 2", "node 3"), names(m));
    assertEquals(Arrays.asList("velocity", "rotation_velocity"), m.node("node 3").wins);
    assertFalse(m.node("node 3").described);
    assertTrue(Float.isNaN(m.node("node 3").voteMax));
    assertThat(m.explanation, hasItem("node 3 sets velocity, rotation_velocity (vote 3.00)"));
    assertThat(m.warnings.get(0), containsString("UBF_HIERARCHY 42 was not seen"));
    assertTrue(HierarchyModel.of(deliver, s).warnings.isEmpty());
  }

  @Test
  public void allStopHasNoTree() {
    ubf_status_t s = Messages.status(null, 1, new float[0], new boolean[0],
        new int[] {-1, -1, -1, -1}, new int[0]);
    HierarchyModel m = HierarchyModel.of(null, s);
    assertEquals(0, m.hierarchyId);
    assertEquals("ALL_STOP", m.state);
    assertTrue(m.nodes.isEmpty());
    assertThat(m.explanation.get(0), containsString("AllStop"));
    assertTrue(m.warnings.isEmpty());
  }

  /** Issue 12 may grow the capacities: counts come from the messages, arrays of any length. */
  @Test
  public void countsComeFromTheMessagesAtAnyCapacity() {
    int capacity = 256;
    ubf_node_t[] nodes = new ubf_node_t[capacity];
    nodes[0] =
        Messages.node(true, -1, "highest_activation", "root", 1, 0, 1, Messages.V, new int[0]);
    for (int i = 1; i < capacity; i++) {
      nodes[i] = Messages.node(false, (i - 1) / 2, "go_to_xyt", "B" + i, i, 0, 1, Messages.V,
          new int[0]);
    }
    ubf_hierarchy_t h = Messages.hierarchy(77, "Big", nodes, new dbhg.ubf_condition_t[0], capacity);
    float[] votes = new float[capacity];
    boolean[] gates = new boolean[capacity];
    Arrays.fill(gates, true);
    votes[capacity - 1] = 1;
    HierarchyModel m = HierarchyModel.of(h, Messages.status(h, 1, votes, gates,
        new int[] {capacity - 1, capacity - 1, -1, -1}, new int[0]));
    assertEquals(capacity, m.nodes.size());
    assertEquals(Arrays.asList("velocity", "rotation_velocity"), m.node("B255").wins);
    assertEquals(8, m.node("B255").depth);  // a binary tree of 256 nodes
    assertTrue(m.warnings.isEmpty());

    // A declared count beyond the arrays (no decoded message has one: the arrays hold exactly
    // their counts) is clamped to them.
    ubf_hierarchy_t small = Messages.findGet(5);
    small.node_count = (short) (small.nodes.length + 10);
    HierarchyModel clamped = HierarchyModel.of(small, Messages.findGetStatus(small, 1));
    assertEquals(small.nodes.length, clamped.nodes.size());
  }

  @Test
  public void aBrokenParentIsDrawnAtTheTopAndReported() {
    ubf_hierarchy_t h = Messages.deliver(3);
    h.nodes[2].parent = 3;  // a later node: not a tree the controller would accept
    HierarchyModel m = HierarchyModel.of(h, Messages.status(h, 1, new float[] {0, 0, 0, 3},
        new boolean[] {true, true, true, true}, new int[] {3, 3, -1, -1}, new int[] {0, 0}));
    assertEquals(4, m.nodes.size());
    assertEquals(0, m.node("SonarAroundObstacle").depth);
    assertThat(m.warnings.get(0), containsString("node 2 names parent 3"));
  }

  @Test
  public void numbersPrintShort() {
    assertEquals("5.5", HierarchyModel.number(5.5));
    assertEquals("-5.5", HierarchyModel.number(-5.5));
    assertEquals("100000", HierarchyModel.number(100000));
    assertEquals("0.6", HierarchyModel.number(0.6));
    assertEquals("?", HierarchyModel.vote(Float.NaN));
  }
}
