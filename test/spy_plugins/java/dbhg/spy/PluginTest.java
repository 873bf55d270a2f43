package dbhg.spy;

import static org.hamcrest.CoreMatchers.hasItem;
import static org.hamcrest.MatcherAssert.assertThat;
import static org.junit.Assert.assertEquals;
import static org.junit.Assert.assertFalse;
import static org.junit.Assert.assertNotNull;
import static org.junit.Assert.assertTrue;

import dbhg.dbhg_status_t;
import dbhg.ubf_hierarchy_t;
import dbhg.ubf_status_t;
import java.util.List;
import javax.swing.Action;
import javax.swing.JDesktopPane;
import javax.swing.SwingUtilities;
import lcm.lcm.LCM;
import lcm.spy.ChannelData;
import org.junit.Test;

/**
 * The plugins as lcm-spy drives them (getAction(null, null) for the menu name, then the action on
 * a desktop pane), over LCM's in-process memq bus (the test runs with -Ddbhg.lcm.url=memq://).
 */
public class PluginTest {
  @Test
  public void eachPluginHandlesItsTypeOnly() {
    UbfHierarchyPlugin h = new UbfHierarchyPlugin();
    DbhgQueuePlugin q = new DbhgQueuePlugin();
    assertTrue(h.canHandle(ubf_status_t.LCM_FINGERPRINT));
    assertFalse(h.canHandle(dbhg_status_t.LCM_FINGERPRINT));
    assertFalse(h.canHandle(ubf_hierarchy_t.LCM_FINGERPRINT));
    assertTrue(q.canHandle(dbhg_status_t.LCM_FINGERPRINT));
    assertFalse(q.canHandle(ubf_status_t.LCM_FINGERPRINT));
    // lcm-spy's PluginStarter reads the menu entry's name from getAction(null, null).
    assertEquals(UbfHierarchyPlugin.NAME, h.getAction(null, null).getValue(Action.NAME));
    assertEquals(DbhgQueuePlugin.NAME, q.getAction(null, null).getValue(Action.NAME));
  }

  private static void waitFor(java.util.function.BooleanSupplier ok) throws Exception {
    for (int i = 0; i < 100 && !ok.getAsBoolean(); i++) Thread.sleep(50);
  }

  @Test
  public void theHierarchyViewFollowsTheBusThroughASwap() throws Exception {
    assertEquals("memq://", BusTap.resolveUrl());
    UbfHierarchyPlugin plugin = new UbfHierarchyPlugin();  // as lcm-spy makes it at start-up
    LCM bus = BusTap.shared().lcm();
    assertNotNull(bus);
    ubf_hierarchy_t findGet = Messages.findGet(101);
    ubf_hierarchy_t deliver = Messages.deliver(102);
    bus.publish("UBF_HIERARCHY", findGet);  // before the view opens, as in a real run
    bus.publish("UBF_HIERARCHY", deliver);
    waitFor(() -> BusTap.shared().hierarchies.get(102) != null);

    ChannelData cd = new ChannelData();
    cd.name = "UBF_STATUS";
    cd.last = Messages.findGetStatus(findGet, 1);
    JDesktopPane desktop = new JDesktopPane();
    desktop.setSize(900, 700);
    SwingUtilities.invokeAndWait(() -> plugin.getAction(desktop, cd).actionPerformed(null));
    List<HierarchyView> views = ViewWindow.open(HierarchyView.class);
    HierarchyView view = views.get(views.size() - 1);
    assertEquals("Find/Get", model(view).hierarchyName);

    bus.publish("UBF_STATUS", Messages.status(deliver, 2, new float[] {3, 0, 0, 3},
        new boolean[] {true, true, true, true}, new int[] {3, 3, -1, -1}, new int[] {0, 0}));
    waitFor(() -> {
      HierarchyModel m = model(view);
      return m != null && m.hierarchyId == 102;
    });
    HierarchyModel m = model(view);
    assertEquals("Deliver", m.hierarchyName);
    assertTrue(m.known);
    assertEquals("GoToXYT", m.winners.get(0));
    assertEquals(1, desktop.getAllFrames().length);
    SwingUtilities.invokeAndWait(() -> desktop.getAllFrames()[0].doDefaultCloseAction());
    assertFalse(ViewWindow.open(HierarchyView.class).contains(view));
  }

  @Test
  public void theQueueViewShowsTheLatestStatus() throws Exception {
    DbhgQueuePlugin plugin = new DbhgQueuePlugin();
    ChannelData cd = new ChannelData();
    cd.name = "DBHG_STATUS";
    JDesktopPane desktop = new JDesktopPane();
    desktop.setSize(700, 600);
    SwingUtilities.invokeAndWait(() -> plugin.getAction(desktop, cd).actionPerformed(null));
    List<QueueView> views = ViewWindow.open(QueueView.class);
    QueueView view = views.get(views.size() - 1);
    BusTap.shared().lcm().publish("DBHG_STATUS", QueueModelTest.collecting());
    waitFor(() -> view.snapshot() != null);
    QueueModel m = view.snapshot();
    assertEquals("Deliver", m.current().name);
    SwingUtilities.invokeAndWait(view::refresh);
    SwingUtilities.invokeAndWait(() -> view.panel.render(700));
    java.util.concurrent.atomic.AtomicReference<List<String>> drawn =
        new java.util.concurrent.atomic.AtomicReference<>();
    SwingUtilities.invokeAndWait(() -> drawn.set(view.panel.drawnText()));
    assertThat(drawn.get(), hasItem("OP 3  Drop"));
  }

  private static HierarchyModel model(HierarchyView view) {
    final HierarchyModel[] out = new HierarchyModel[1];
    try {
      SwingUtilities.invokeAndWait(() -> {
        view.refresh();
        out[0] = view.panel.model();
      });
    } catch (Exception e) {
      throw new AssertionError(e);
    }
    return out[0];
  }
}
