package dbhg.spy;

import dbhg.ubf_status_t;
import java.awt.event.ActionEvent;
import javax.swing.AbstractAction;
import javax.swing.Action;
import javax.swing.JDesktopPane;
import lcm.spy.ChannelData;
import lcm.spy.SpyPlugin;

/**
 * lcm-spy plugin for ubf_status_t: the running hierarchy as a tree (from the UBF_HIERARCHY the
 * status names), with votes, gates, winners, conditions and the controller's counters. lcm-spy
 * finds it on its classpath and offers it for UBF_STATUS (double-click or the channel's menu).
 */
public final class UbfHierarchyPlugin implements SpyPlugin {
  static final String NAME = "DBHG hierarchy view";

  /** lcm-spy makes one at start-up: hierarchies are cached from then on. */
  public UbfHierarchyPlugin() {
    BusTap.shared();
  }

  @Override
  public boolean canHandle(long fingerprint) {
    return fingerprint == ubf_status_t.LCM_FINGERPRINT;
  }

  @Override
  public Action getAction(JDesktopPane desktop, ChannelData cd) {
    return new AbstractAction(NAME) {
      private static final long serialVersionUID = 1L;

      @Override
      public void actionPerformed(ActionEvent e) {
        HierarchyView.open(desktop, cd.name, cd.last);
      }
    };
  }
}
