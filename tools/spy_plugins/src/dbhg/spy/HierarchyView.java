package dbhg.spy;

import dbhg.ubf_status_t;
import java.awt.Dimension;
import javax.swing.JDesktopPane;

/** One open hierarchy view: a status channel's tracker, fed from the bus, and its panel. */
final class HierarchyView {
  final String channel;
  final HierarchyTracker tracker;
  final HierarchyPanel panel = new HierarchyPanel();
  private long shown = -1;

  private HierarchyView(String channel, HierarchyCache cache) {
    this.channel = channel;
    this.tracker = new HierarchyTracker(cache);
  }

  /** Opens a view of `channel` (a UBF_STATUS channel) in `desktop`; `last` seeds it. */
  static HierarchyView open(JDesktopPane desktop, String channel, Object last) {
    HierarchyView view = new HierarchyView(channel, BusTap.shared().hierarchies);
    if (last instanceof ubf_status_t) view.tracker.onStatus((ubf_status_t) last);
    ViewWindow.open(desktop, "Hierarchy: " + channel, view, view.panel, new Dimension(1000, 720),
        view::refresh, channel, ubf_status_t::new, view.tracker::onStatus);
    return view;
  }

  /** On Swing's thread: shows the latest status with its hierarchy when either changed. */
  void refresh() {
    long v = tracker.version();
    if (v == shown) return;
    shown = v;
    HierarchyModel m = tracker.snapshot();
    if (m != null) panel.show(m, tracker.history());
  }
}
