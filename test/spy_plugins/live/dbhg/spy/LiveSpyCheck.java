package dbhg.spy;

import dbhg.dbhg_status_t;
import dbhg.ubf_hierarchy_t;
import dbhg.ubf_status_t;
import java.awt.Color;
import java.awt.Frame;
import java.awt.Point;
import java.awt.Rectangle;
import java.awt.Robot;
import java.awt.Toolkit;
import java.awt.image.BufferedImage;
import java.io.File;
import java.io.IOException;
import java.nio.charset.StandardCharsets;
import java.util.ArrayList;
import java.util.Collections;
import java.util.HashSet;
import java.util.LinkedHashMap;
import java.util.List;
import java.util.Map;
import java.util.Set;
import java.util.concurrent.atomic.AtomicReference;
import javax.imageio.ImageIO;
import javax.swing.SwingUtilities;
import lcm.lcm.LCM;
import lcm.lcm.LCMDataInputStream;
import lcm.spy.ChannelData;
import lcm.spy.Spy;
import lcm.spy.SpyAccess;
import lcm.spy.SpyPlugin;

/**
 * The person-level check: runs the real lcm-spy on the live bus (under Xvfb), opens both plugins
 * through lcm-spy's own menu action, and compares what the plugins drew with what this process
 * itself received from the bus: the running hierarchy's node names, votes, conditions and the
 * winner of each control, before and after a hierarchy swap, and the dispatch queue's items.
 * Then it takes a screenshot of the screen and off-screen renders of the views (PNG).
 *
 * <p>usage: LiveSpyCheck URL OUT_DIR READY_FILE TIMEOUT_S
 */
public final class LiveSpyCheck {
  private final Map<Long, ubf_hierarchy_t> hierarchies = new LinkedHashMap<>();
  private final Map<Long, ubf_status_t> statusByTick = bounded(4000);
  private final Map<Long, dbhg_status_t> queueBySeq = bounded(2000);
  private final List<String> failures = new ArrayList<>();

  private static <K, V> Map<K, V> bounded(int n) {
    return new LinkedHashMap<K, V>() {
      private static final long serialVersionUID = 1L;

      @Override
      protected boolean removeEldestEntry(Map.Entry<K, V> eldest) {
        return size() > n;
      }
    };
  }

  /** This process's own decoding of a name: the bytes before the first NUL. */
  private static String name(byte[] b) {
    int n = 0;
    while (n < b.length && b[n] != 0) n++;
    return new String(b, 0, n, StandardCharsets.UTF_8);
  }

  /** Keeps every message of `channel` (decoded here, not by the plugins) under its key. */
  private <T> void record(LCM lcm, String channel, BusTap.Decoder<T> decoder,
      java.util.function.Function<T, Long> key, Map<Long, T> into) {
    lcm.subscribe(channel, (LCM l, String ch, LCMDataInputStream in) -> {
      try {
        T msg = decoder.decode(in);
        synchronized (this) {
          into.put(key.apply(msg), msg);
        }
      } catch (IOException e) {
        System.out.println("undecodable " + channel + ": " + e);
      }
    });
  }

  private void listen(LCM lcm) {
    record(lcm, "UBF_HIERARCHY", ubf_hierarchy_t::new, h -> h.hierarchy_id, hierarchies);
    record(lcm, "UBF_STATUS", ubf_status_t::new, s -> s.tick, statusByTick);
    record(lcm, "DBHG_STATUS", dbhg_status_t::new, s -> s.header.seq, queueBySeq);
  }

  private void fail(String what) {
    failures.add(what);
    System.out.println("FAIL: " + what);
  }

  private static <T> T onSwing(java.util.function.Supplier<T> f) throws Exception {
    AtomicReference<T> out = new AtomicReference<>();
    SwingUtilities.invokeAndWait(() -> out.set(f.get()));
    return out.get();
  }

  /** What the hierarchy view painted last: its model and its strings, read together. */
  private static final class Painted<M> {
    final M model;
    final List<String> text;

    Painted(M model, List<String> text) {
      this.model = model;
      this.text = text;
    }

    String joined() {
      return String.join(" ", text);
    }
  }

  private static <M> Painted<M> painted(ModelPanel<M> panel) throws Exception {
    return onSwing(() -> new Painted<>(panel.drawnModel(), panel.drawnText()));
  }

  private static boolean ready(HierarchyModel m, long notId) {
    if (m == null || !m.known || m.nodes.isEmpty() || m.hierarchyId == notId) return false;
    for (String w : m.winners) {
      if (w != null) return true;
    }
    return false;
  }

  /** The drawn hierarchy against this process's own copy of the same two messages. */
  private void checkHierarchy(Painted<HierarchyModel> p) {
    int before = failures.size();
    HierarchyModel m = p.model;
    ubf_hierarchy_t h;
    ubf_status_t s;
    synchronized (this) {
      h = hierarchies.get(m.hierarchyId);
      s = statusByTick.get(m.tick);
    }
    if (h == null) {
      fail("the view shows hierarchy " + m.hierarchyId + ", never seen on UBF_HIERARCHY here");
      return;
    }
    if (s == null || s.hierarchy_id != m.hierarchyId) {
      fail("the view shows tick " + m.tick + ", not a UBF_STATUS of hierarchy " + m.hierarchyId);
      return;
    }
    List<String> busNames = new ArrayList<>();
    for (int i = 0; i < h.node_count; i++) busNames.add(name(h.nodes[i].name));
    List<String> viewNames = new ArrayList<>();
    for (HierarchyModel.Node n : m.nodes) viewNames.add(n.name);
    List<String> a = new ArrayList<>(busNames);
    List<String> b = new ArrayList<>(viewNames);
    Collections.sort(a);
    Collections.sort(b);
    if (!a.equals(b)) fail("node names: bus " + busNames + ", view " + viewNames);
    for (String n : busNames) {
      if (!p.text.contains(n)) fail("node '" + n + "' was not drawn");
    }
    for (HierarchyModel.Node n : m.nodes) {
      if (Float.compare(n.vote, s.node_vote[n.index]) != 0) {
        fail(n.name + "'s vote: bus " + s.node_vote[n.index] + ", view " + n.vote);
      }
      if (!name(h.nodes[n.index].type).equals(n.type)) fail(n.name + "'s type differs");
    }
    // The winner of each control, by the bus's indices into the bus's hierarchy.
    Map<Integer, List<String>> wonBy = new LinkedHashMap<>();
    List<String> busWinners = new ArrayList<>();
    for (int c = 0; c < s.winner.length; c++) {
      int w = s.winner[c];
      busWinners.add(w >= 0 && w < h.node_count ? name(h.nodes[w].name) : null);
      if (w >= 0) wonBy.computeIfAbsent(w, k -> new ArrayList<>()).add(Vocabulary.control(c));
    }
    if (!busWinners.equals(m.winners)) fail("winners: bus " + busWinners + ", view " + m.winners);
    for (Map.Entry<Integer, List<String>> e : wonBy.entrySet()) {
      String label = String.join(", ", e.getValue());
      if (!p.text.contains(label)) fail("the winner label '" + label + "' was not drawn");
      String line = name(h.nodes[e.getKey()].name) + " sets " + label;
      if (!p.joined().contains(line)) fail("the why line '" + line + "...' was not drawn");
    }
    for (int i = 0; i < h.condition_count; i++) {
      String cn = name(h.conditions[i].name);
      if (i >= m.conditions.size() || !m.conditions.get(i).name.equals(cn)
          || m.conditions.get(i).value != HierarchyModel.Truth.of(s.condition_value[i])) {
        fail("condition " + i + " (" + cn + ") differs from the bus");
      }
    }
    System.out.println("hierarchy " + m.hierarchyId + " '" + m.hierarchyName + "' at tick "
        + m.tick + ": " + busNames.size() + " nodes " + busNames + ", winners per control "
        + busWinners + ", " + h.condition_count + " conditions: "
        + (failures.size() == before ? "drawn as on the bus" : "NOT drawn as on the bus"));
  }

  private void checkQueue(Painted<QueueModel> p) {
    int before = failures.size();
    QueueModel m = p.model;
    if (m == null) {
      fail("the queue view drew no DBHG_STATUS");
      return;
    }
    dbhg_status_t s;
    synchronized (this) {
      s = queueBySeq.get(m.seq);
    }
    if (s == null) {
      fail("the queue view shows DBHG_STATUS seq " + m.seq + ", not received here");
      return;
    }
    if (s.item_count != m.items.size()) {
      fail("items: bus " + s.item_count + ", view " + m.items.size());
    }
    String joined = p.joined();
    List<String> seen = new ArrayList<>();
    for (int i = 0; i < s.item_count && i < m.items.size(); i++) {
      QueueModel.Item it = m.items.get(i);
      String status = Vocabulary.itemStatus(s.items[i].status);
      if (!it.name.equals(s.items[i].name) || !it.status.equals(status)) {
        fail("item " + i + ": bus " + s.items[i].name + " " + status + ", view " + it.name + " "
            + it.status);
      }
      if (!p.text.contains("OP " + s.items[i].op_id + "  " + s.items[i].name)) {
        fail("item " + s.items[i].name + " was not drawn");
      }
      for (String beh : s.items[i].behaviors) {
        if (!joined.contains(beh)) fail("behavior " + beh + " of " + it.name + " was not drawn");
      }
      seen.add(s.items[i].name + " " + status);
    }
    System.out.println("dispatch queue (DBHG_STATUS seq " + m.seq + "): " + seen
        + ", executive " + m.executiveState + ": "
        + (failures.size() == before ? "drawn as on the bus" : "NOT drawn as on the bus"));
  }

  private static int count(BufferedImage image, Rectangle r, Color c) {
    int n = 0;
    for (int y = Math.max(0, r.y); y < Math.min(image.getHeight(), r.y + r.height); y++) {
      for (int x = Math.max(0, r.x); x < Math.min(image.getWidth(), r.x + r.width); x++) {
        if ((image.getRGB(x, y) & 0xffffff) == (c.getRGB() & 0xffffff)) n++;
      }
    }
    return n;
  }

  private static int colours(BufferedImage image) {
    Set<Integer> seen = new HashSet<>();
    for (int y = 0; y < image.getHeight(); y += 2) {
      for (int x = 0; x < image.getWidth(); x += 2) seen.add(image.getRGB(x, y));
    }
    return seen.size();
  }

  private static void place(String titlePrefix, Rectangle bounds) {
    for (Frame f : Frame.getFrames()) {
      if (f.isVisible() && f.getTitle().startsWith(titlePrefix)) f.setBounds(bounds);
    }
  }

  private int run(String url, File out, File readyFile, double timeoutS) throws Exception {
    long deadline = System.currentTimeMillis() + (long) (timeoutS * 1000);
    Spy spy = new Spy(url);
    LCM lcm = new LCM(url);
    listen(lcm);
    SpyPlugin hierarchyPlugin = null;
    SpyPlugin queuePlugin = null;
    for (SpyPlugin p : SpyAccess.plugins(spy)) {
      if (p instanceof UbfHierarchyPlugin) hierarchyPlugin = p;
      if (p instanceof DbhgQueuePlugin) queuePlugin = p;
    }
    if (hierarchyPlugin == null || queuePlugin == null) {
      fail("lcm-spy did not find both plugins on its classpath: " + SpyAccess.plugins(spy));
      return 1;
    }
    System.out.println("lcm-spy found the plugins: " + SpyAccess.plugins(spy).size());
    if (!readyFile.createNewFile()) System.out.println("ready file already there");

    ChannelData status = null;
    ChannelData queue = null;
    while ((status == null || queue == null) && System.currentTimeMillis() < deadline) {
      Thread.sleep(100);
      status = SpyAccess.channel(spy, "UBF_STATUS");
      queue = SpyAccess.channel(spy, "DBHG_STATUS");
    }
    if (status == null || queue == null) {
      fail("lcm-spy saw no UBF_STATUS or DBHG_STATUS");
      return 1;
    }
    final ChannelData statusCd = status;
    final ChannelData queueCd = queue;
    final SpyPlugin hp = hierarchyPlugin;
    final SpyPlugin qp = queuePlugin;
    SwingUtilities.invokeAndWait(() -> {
      SpyAccess.open(spy, hp, statusCd);
      SpyAccess.open(spy, qp, queueCd);
    });
    HierarchyView hv = ViewWindow.open(HierarchyView.class).get(0);
    QueueView qv = ViewWindow.open(QueueView.class).get(0);
    Thread.sleep(500);
    SwingUtilities.invokeAndWait(() -> {
      place("Hierarchy: ", new Rectangle(0, 0, 1040, 1000));
      place("Dispatch queue: ", new Rectangle(1040, 0, 560, 560));
      place("LCM Spy", new Rectangle(1040, 560, 560, 440));
    });

    // Before and after a swap: the first hierarchy with a winner, then another one.
    long firstId = Long.MIN_VALUE;
    List<String> shown = new ArrayList<>();
    Painted<HierarchyModel> last = null;
    for (int phase = 0; phase < 2; phase++) {
      Painted<HierarchyModel> p = painted(hv.panel);
      while (!ready(p.model, firstId) && System.currentTimeMillis() < deadline) {
        Thread.sleep(200);
        p = painted(hv.panel);
      }
      if (!ready(p.model, firstId)) {
        fail(phase == 0 ? "the hierarchy view never drew a hierarchy with a winner"
            : "the hierarchy view did not follow a swap (still " + shown + ")");
        break;
      }
      checkHierarchy(p);
      firstId = p.model.hierarchyId;
      shown.add(p.model.hierarchyName);
      last = p;
      screenshot(hv, new File(out, "spy_screen_" + (phase + 1) + ".png"));
    }
    Painted<QueueModel> q = painted(qv.panel);
    while (q.model == null && System.currentTimeMillis() < deadline) {
      Thread.sleep(200);
      q = painted(qv.panel);
    }
    checkQueue(q);

    // Off-screen renders of the models last drawn.
    if (last != null) {
      HierarchyPanel off = new HierarchyPanel();
      off.show(last.model, hv.tracker.history());
      BufferedImage image = off.render(1000);
      ImageIO.write(image, "png", new File(out, "hierarchy_render.png"));
      int wp = count(image, new Rectangle(0, 0, image.getWidth(), image.getHeight()),
          ModelPanel.WINNER);
      System.out.println("off-screen hierarchy render: " + image.getWidth() + "x"
          + image.getHeight() + ", " + colours(image) + " colours, " + wp + " winner pixels");
      if (colours(image) < 20 || wp < 50) fail("the off-screen hierarchy render is blank");
    }
    if (q.model != null) {
      QueuePanel off = new QueuePanel();
      off.show(q.model);
      BufferedImage image = off.render(760);
      ImageIO.write(image, "png", new File(out, "queue_render.png"));
      if (colours(image) < 20) fail("the off-screen queue render is blank");
    }
    System.out.println((failures.isEmpty() ? "PASS" : "FAIL (" + failures.size() + ")")
        + ": hierarchies drawn " + shown);
    return failures.isEmpty() ? 0 : 1;
  }

  /** The screen as a person sees it; the hierarchy view on it must show a winner highlight. */
  private void screenshot(HierarchyView hv, File png) throws Exception {
    Thread.sleep(2 * ViewWindow.REFRESH_MS + 300);  // the views repaint what they were shown
    Rectangle screen = new Rectangle(Toolkit.getDefaultToolkit().getScreenSize());
    BufferedImage shot = new Robot().createScreenCapture(screen);
    ImageIO.write(shot, "png", png);
    Rectangle onScreen = onSwing(() -> {
      Point at = hv.panel.getLocationOnScreen();
      Rectangle vis = hv.panel.getVisibleRect();
      return new Rectangle(at.x + vis.x, at.y + vis.y, vis.width, vis.height);
    });
    int winnerPixels = count(shot, onScreen, ModelPanel.WINNER);
    System.out.println("screenshot " + png + ": " + colours(shot) + " colours, " + winnerPixels
        + " winner-highlight pixels in the hierarchy view at " + onScreen);
    if (winnerPixels < 50) fail("the screenshot shows no winner highlight in the hierarchy view");
  }

  public static void main(String[] args) throws Exception {
    if (args.length != 4) {
      System.err.println("usage: LiveSpyCheck URL OUT_DIR READY_FILE TIMEOUT_S");
      System.exit(2);
    }
    File out = new File(args[1]);
    if (!out.isDirectory() && !out.mkdirs()) {
      System.err.println("LiveSpyCheck: cannot create " + out);
      System.exit(2);
    }
    int rc = new LiveSpyCheck().run(args[0], out, new File(args[2]), Double.parseDouble(args[3]));
    System.exit(rc);
  }
}
