package dbhg.spy;

import static org.hamcrest.CoreMatchers.hasItem;
import static org.hamcrest.MatcherAssert.assertThat;
import static org.junit.Assert.assertEquals;
import static org.junit.Assert.assertTrue;

import dbhg.ubf_hierarchy_t;
import dbhg.ubf_node_t;
import java.awt.Color;
import java.awt.image.BufferedImage;
import java.util.Arrays;
import java.util.Collections;
import java.util.List;
import org.junit.Test;

/** Off-screen renders of the panels: what they draw, read back from the paint and the pixels. */
public class PanelRenderTest {
  static int count(BufferedImage image, Color c) {
    int n = 0;
    for (int y = 0; y < image.getHeight(); y++) {
      for (int x = 0; x < image.getWidth(); x++) {
        if ((image.getRGB(x, y) & 0xffffff) == (c.getRGB() & 0xffffff)) n++;
      }
    }
    return n;
  }

  /** Distinct colours: a blank or one-colour image has 1. */
  static int colours(BufferedImage image) {
    java.util.HashSet<Integer> seen = new java.util.HashSet<>();
    for (int y = 0; y < image.getHeight(); y += 2) {
      for (int x = 0; x < image.getWidth(); x += 2) seen.add(image.getRGB(x, y));
    }
    return seen.size();
  }

  @Test
  public void hierarchyPanelDrawsTreeVotesGatesWinnersAndConditions() {
    ubf_hierarchy_t h = Messages.findGet(41);
    HierarchyModel m = HierarchyModel.of(h, Messages.findGetStatus(h, 7));
    HierarchyPanel p = new HierarchyPanel();
    p.show(m, Arrays.asList("AllStop", "Find/Get"));
    BufferedImage image = p.render(1000);
    List<String> drawn = p.drawnText();
    for (HierarchyModel.Node n : m.nodes) {
      assertThat(drawn, hasItem(n.name));
      assertThat(drawn, hasItem(n.type));
    }
    assertThat(drawn, hasItem("velocity, rotation_velocity"));  // LaserApproachTarget's wins
    assertThat(drawn, hasItem("camera"));
    assertThat(drawn, hasItem("closed"));  // Grab's gate
    assertThat(drawn, hasItem("target-visible = true"));  // ... and its failing term
    assertThat(drawn, hasItem("target-visible: false (color=yellow)"));
    assertThat(drawn, hasItem("not-carrying: true"));
    assertThat(drawn, hasItem("6.00  in 0.00..6.00"));
    assertThat(drawn, hasItem("hierarchy 41"));
    assertThat(drawn, hasItem("ran since this view opened: AllStop > Find/Get"));
    assertTrue(count(image, ModelPanel.WINNER) > 100);
    assertTrue(count(image, HierarchyPanel.BAR_FILL) > 100);
    assertTrue(colours(image) > 20);
    assertEquals(m, p.drawnModel());
  }

  /** The largest hierarchy the message carries (its MAX_NODES) is drawn whole. */
  @Test
  public void hierarchyOfFullCapacityIsDrawnWhole() {
    int capacity = ubf_hierarchy_t.MAX_NODES;
    ubf_node_t[] nodes = new ubf_node_t[capacity];
    nodes[0] =
        Messages.node(true, -1, "highest_activation", "root", 1, 0, 5, Messages.V, new int[0]);
    for (int i = 1; i < capacity; i++) {
      boolean arbiter = i < 4;  // three groups under the root, the behaviors spread over them
      nodes[i] = Messages.node(arbiter, arbiter ? 0 : 1 + i % 3,
          arbiter ? "highest_activation" : "go_to_xyt",
          "Behavior" + i, i, 0, 5, Messages.V, new int[] {0});
    }
    ubf_hierarchy_t h = Messages.hierarchy(9, "Full", nodes,
        new dbhg.ubf_condition_t[] {Messages.condition("target-visible")}, capacity);
    float[] votes = new float[capacity];
    boolean[] gates = new boolean[capacity];
    Arrays.fill(votes, 2f);
    Arrays.fill(gates, true);
    HierarchyModel m = HierarchyModel.of(h, Messages.status(h, 1, votes, gates,
        new int[] {capacity - 1, capacity - 1, -1, -1}, new int[] {1}));
    assertEquals(capacity, m.nodes.size());
    HierarchyPanel p = new HierarchyPanel();
    p.show(m, Collections.emptyList());
    BufferedImage image = p.render(1000);
    for (HierarchyModel.Node n : m.nodes) assertThat(p.drawnText(), hasItem(n.name));
    assertTrue("every row fits: " + image.getHeight(), image.getHeight() > capacity * 22);
  }

  @Test
  public void queuePanelDrawsItemsPlansExplanationsAndResources() {
    QueuePanel p = new QueuePanel();
    p.show(QueueModel.of(QueueModelTest.collecting()));
    BufferedImage image = p.render(760);
    List<String> drawn = p.drawnText();
    assertThat(drawn, hasItem("OP 2  Deliver"));
    assertThat(drawn, hasItem("RUNNING"));
    assertThat(drawn, hasItem("COMPLETE"));
    assertThat(drawn, hasItem("QUEUED"));
    assertThat(drawn, hasItem("hierarchy 42   arbiter highest_activation"));
    assertThat(drawn, hasItem("behaviors: LaserAroundObstacle, GoToXYT"));
    assertThat(drawn, hasItem("Running OP 2 Deliver under hierarchy 42."));
    assertThat(drawn, hasItem("laser"));
    assertThat(drawn, hasItem("blobfinder"));  // drawn too, as not available
    assertTrue(count(image, ModelPanel.ACCENT) > 50);
    assertTrue(colours(image) > 20);
  }

  /** lcm-spy started after the dispatch: the status's nodes by index, no invented ranges. */
  @Test
  public void anUnseenHierarchyIsDrawnByIndex() {
    ubf_hierarchy_t deliver = Messages.deliver(42);
    HierarchyPanel p = new HierarchyPanel();
    p.show(HierarchyModel.of(null, Messages.status(deliver, 9, new float[] {3, 0, 0, 3},
        new boolean[] {true, true, true, true}, new int[] {3, 3, -1, -1}, new int[] {0, 0})),
        Collections.emptyList());
    p.render(1000);
    List<String> drawn = p.drawnText();
    assertThat(drawn, hasItem("node 3"));
    assertThat(drawn, hasItem("3.00  (range unknown)"));
    assertThat(drawn, hasItem("velocity, rotation_velocity"));
    for (String s : drawn) assertTrue(s, !s.contains("rank") && !s.contains(" in "));
  }

  @Test
  public void beforeTheFirstMessageTheViewsSaySo() {
    HierarchyPanel h = new HierarchyPanel();
    h.render(600);
    assertEquals(Arrays.asList("Waiting for UBF_STATUS..."), h.drawnText());
    QueuePanel q = new QueuePanel();
    q.render(600);
    assertEquals(Arrays.asList("Waiting for DBHG_STATUS..."), q.drawnText());
  }
}
