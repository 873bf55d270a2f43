package dbhg.spy;

import dbhg.dbhg_status_t;
import java.awt.event.ActionEvent;
import javax.swing.AbstractAction;
import javax.swing.Action;
import javax.swing.JDesktopPane;
import lcm.spy.ChannelData;
import lcm.spy.SpyPlugin;

/**
 * lcm-spy plugin for dbhg_status_t: the Behavior Executive's dispatch queue, each item's status,
 * plan and explanation, and the resources available.
 */
public final class DbhgQueuePlugin implements SpyPlugin {
  static final String NAME = "DBHG dispatch queue";

  public DbhgQueuePlugin() {
    BusTap.shared();
  }

  @Override
  public boolean canHandle(long fingerprint) {
    return fingerprint == dbhg_status_t.LCM_FINGERPRINT;
  }

  @Override
  public Action getAction(JDesktopPane desktop, ChannelData cd) {
    return new AbstractAction(NAME) {
      private static final long serialVersionUID = 1L;

      @Override
      public void actionPerformed(ActionEvent e) {
        QueueView.open(desktop, cd.name, cd.last);
      }
    };
  }
}
