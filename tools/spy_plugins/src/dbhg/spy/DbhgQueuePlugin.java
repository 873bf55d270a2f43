package dbhg.spy;

import dbhg.dbhg_status_t;
import lcm.spy.SpyPlugin;

/**
 * lcm-spy plugin for dbhg_status_t: the Behavior Executive's dispatch queue, each item's status,
 * plan and explanation, and the resources available.
 */
public final class DbhgQueuePlugin extends ViewPlugin implements SpyPlugin {
  static final String NAME = "DBHG dispatch queue";

  public DbhgQueuePlugin() {
    super(dbhg_status_t.LCM_FINGERPRINT, NAME, QueueView::open);
  }
}
