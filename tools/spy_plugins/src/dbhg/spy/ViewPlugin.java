package dbhg.spy;

import java.awt.event.ActionEvent;
import javax.swing.AbstractAction;
import javax.swing.Action;
import javax.swing.JDesktopPane;
import lcm.spy.ChannelData;

/**
 * What both plugins share: one LCM type, one menu name, one view opener. It does not implement
 * SpyPlugin itself: lcm-spy takes only classes that name SpyPlugin among their own interfaces and
 * instantiates every one it finds, so each concrete plugin says {@code implements SpyPlugin}.
 */
abstract class ViewPlugin {
  /** Opens a view of a channel in lcm-spy's desktop pane; `last` is lcm-spy's latest message. */
  interface Opener {
    void open(JDesktopPane desktop, String channel, Object last);
  }

  private final long fingerprint;
  private final String name;
  private final Opener opener;

  /** lcm-spy makes one of each at start-up: the hierarchy cache listens from then on. */
  ViewPlugin(long fingerprint, String name, Opener opener) {
    this.fingerprint = fingerprint;
    this.name = name;
    this.opener = opener;
    BusTap.shared();
  }

  public boolean canHandle(long fp) {
    return fp == fingerprint;
  }

  public Action getAction(JDesktopPane desktop, ChannelData cd) {
    return new AbstractAction(name) {
      private static final long serialVersionUID = 1L;

      @Override
      public void actionPerformed(ActionEvent e) {
        opener.open(desktop, cd.name, cd.last);
      }
    };
  }
}
