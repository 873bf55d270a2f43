package dbhg.spy;

import dbhg.dbhg_status_t;
import java.awt.Dimension;
import javax.swing.JDesktopPane;

/** One open queue view: a DBHG_STATUS channel's latest message and its panel. */
final class QueueView {
  final String channel;
  final QueuePanel panel = new QueuePanel();
  private dbhg_status_t latest;
  private long received;
  private long shown = -1;

  private QueueView(String channel) {
    this.channel = channel;
  }

  static QueueView open(JDesktopPane desktop, String channel, Object last) {
    QueueView view = new QueueView(channel);
    if (last instanceof dbhg_status_t) view.onStatus((dbhg_status_t) last);
    ViewWindow.open(desktop, "Dispatch queue: " + channel, view, view.panel,
        new Dimension(760, 640), view::refresh, channel, dbhg_status_t::new, view::onStatus);
    return view;
  }

  synchronized void onStatus(dbhg_status_t s) {
    latest = s;
    received++;
  }

  /** The model of the latest status, or null before the first. */
  synchronized QueueModel snapshot() {
    return latest == null ? null : QueueModel.of(latest);
  }

  void refresh() {
    long v;
    synchronized (this) {
      v = received;
    }
    if (v == shown) return;
    shown = v;
    QueueModel m = snapshot();
    if (m != null) panel.show(m);
  }
}
