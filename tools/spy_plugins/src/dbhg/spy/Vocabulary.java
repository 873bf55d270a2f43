package dbhg.spy;

import java.nio.charset.StandardCharsets;
import java.util.ArrayList;
import java.util.List;

/**
 * The bus's names for its numbers (DESIGN.md section 4 and the lcmtypes' constants), and the
 * decoding of the fixed NUL-terminated name arrays that controller-bound types carry.
 */
public final class Vocabulary {
  private Vocabulary() {}

  /** Controls in the order of ubf_status_t.winner and of ubf_node_t.controls' bits. */
  static final String[] CONTROLS = {"velocity", "rotation_velocity", "gripper", "camera"};
  /** Data sources in the order of the ubf_hierarchy_t DATA_* bits. */
  static final String[] DATA = {
    "position", "odometry", "sonar", "laser", "blobfinder", "gripper", "bumpers",
    "pose-estimate", "map"
  };
  private static final String[] REJECT_REASONS = {
    "none", "shape", "capacity", "unknown behavior", "unknown arbiter", "unknown predicate",
    "parameter", "duplicate id", "gate", "name"
  };
  private static final String[] CONTROLLER_STATES = {"ALL_STOP", "RUNNING", "STALE_STOP"};
  private static final String[] EXECUTIVE_STATES = {
    "IDLE", "SWITCHING_ON", "DISPATCHING", "RUNNING", "ALL_STOP"
  };
  private static final String[] ITEM_STATUSES = {
    "QUEUED", "PLANNED", "PLAN_FAILED", "DISPATCHED", "RUNNING", "COMPLETE", "FAILED", "CANCELLED"
  };
  private static final String[] POLICIES = {"none", "strict", "lenient"};

  /** The text before the first NUL (all of it when there is none); null gives "". */
  public static String text(byte[] bytes) {
    if (bytes == null) return "";
    int n = 0;
    while (n < bytes.length && bytes[n] != 0) n++;
    return new String(bytes, 0, n, StandardCharsets.UTF_8);
  }

  /** Whether the array holds a NUL terminator (the controller rejects names without one). */
  static boolean terminated(byte[] bytes) {
    if (bytes == null) return false;
    for (byte b : bytes) {
      if (b == 0) return true;
    }
    return false;
  }

  static String control(int index) {
    return named(CONTROLS, index, "control ");
  }

  /** Names of the set bits of a mask over `names`; unknown bits as "bit N". */
  static List<String> bits(int mask, String[] names) {
    List<String> out = new ArrayList<>();
    for (int bit = 0; bit < 32; bit++) {
      if ((mask & (1 << bit)) != 0) out.add(bit < names.length ? names[bit] : "bit " + bit);
    }
    return out;
  }

  static String rejectReason(int code) {
    return named(REJECT_REASONS, code, "reason ");
  }

  static String controllerState(int code) {
    return named(CONTROLLER_STATES, code, "state ");
  }

  static String executiveState(int code) {
    return named(EXECUTIVE_STATES, code, "state ");
  }

  static String itemStatus(int code) {
    return named(ITEM_STATUSES, code, "status ");
  }

  static String policy(int code) {
    return named(POLICIES, code, "policy ");
  }

  private static String named(String[] names, int index, String prefix) {
    return index >= 0 && index < names.length ? names[index] : prefix + index;
  }
}
