package dbhg.spy;

import dbhg.ubf_status_t;
import lcm.spy.SpyPlugin;

/**
 * lcm-spy plugin for ubf_status_t: the running hierarchy as a tree (from the UBF_HIERARCHY the
 * status names), with votes, gates, winners, conditions and the controller's counters. lcm-spy
 * finds it on its classpath and offers it for UBF_STATUS (double-click or the channel's menu).
 */
public final class UbfHierarchyPlugin extends ViewPlugin implements SpyPlugin {
  static final String NAME = "DBHG hierarchy view";

  public UbfHierarchyPlugin() {
    super(ubf_status_t.LCM_FINGERPRINT, NAME, HierarchyView::open);
  }
}
