package dbhg.spy;

import dbhg.dbhg_item_t;
import dbhg.dbhg_status_t;
import dbhg.header_t;
import dbhg.ubf_condition_t;
import dbhg.ubf_gate_t;
import dbhg.ubf_hierarchy_t;
import dbhg.ubf_node_t;
import dbhg.ubf_param_t;
import dbhg.ubf_status_t;
import java.nio.charset.StandardCharsets;
import java.util.ArrayList;
import java.util.Arrays;
import java.util.IdentityHashMap;
import java.util.List;
import java.util.Map;

/** Messages as the sequencer and the controller fill them, built in Java for the model tests. */
final class Messages {
  private Messages() {}

  static final int V = ubf_hierarchy_t.CONTROL_VELOCITY | ubf_hierarchy_t.CONTROL_ROTATION_VELOCITY;
  static final int GRIPPER = ubf_hierarchy_t.CONTROL_GRIPPER;
  static final int CAMERA = ubf_hierarchy_t.CONTROL_CAMERA;

  /** A name in a fixed array of `size` bytes, NUL-padded (as the C++ side writes it). */
  static byte[] name(String s, int size) {
    return Arrays.copyOf(s.getBytes(StandardCharsets.UTF_8), size);
  }

  /** A variable-length name (UBF_HIERARCHY's names carry their size). */
  static byte[] text(String s) {
    return s.getBytes(StandardCharsets.UTF_8);
  }

  static ubf_param_t param(String name, double value) {
    ubf_param_t p = new ubf_param_t();
    p.name = text(name);
    p.name_size = (byte) p.name.length;
    p.value = value;
    p.text = new byte[0];
    return p;
  }

  static ubf_param_t param(String name, String text) {
    ubf_param_t p = param(name, 0.0);
    p.is_text = true;
    p.text = text(text);
    p.text_size = (byte) p.text.length;
    return p;
  }

  // The parameters of each node and condition until hierarchy() puts them in the table.
  private static final Map<Object, ubf_param_t[]> PENDING = new IdentityHashMap<>();

  /** gateConditions: condition indices that must be true; a negative -i asks index i false. */
  static ubf_node_t node(boolean arbiter, int parent, String type, String name, int rank,
      float min, float max, int controls, int[] gateConditions, ubf_param_t... params) {
    ubf_node_t n = new ubf_node_t();
    n.kind = arbiter ? ubf_node_t.KIND_ARBITER : ubf_node_t.KIND_BEHAVIOR;
    n.parent = (short) parent;
    n.type = text(type);
    n.type_size = (byte) n.type.length;
    n.name = text(name);
    n.name_size = (byte) n.name.length;
    n.rank = rank;
    n.seq = 1;
    n.vote_min = min;
    n.vote_max = max;
    n.controls = (byte) controls;
    n.params = new short[0];
    PENDING.put(n, params);
    n.gate_count = (short) gateConditions.length;
    n.gates = new ubf_gate_t[gateConditions.length];
    for (int i = 0; i < n.gates.length; i++) {
      n.gates[i] = new ubf_gate_t();
      n.gates[i].condition = (short) Math.abs(gateConditions[i]);
      n.gates[i].value = gateConditions[i] >= 0;  // a negative index asks for false
    }
    return n;
  }

  static ubf_condition_t condition(String name, ubf_param_t... params) {
    ubf_condition_t c = new ubf_condition_t();
    c.name = text(name);
    c.name_size = (byte) c.name.length;
    c.params = new short[0];
    PENDING.put(c, params);
    return c;
  }

  /** Indexes of `params` in `table`, appending those not there yet. */
  private static short[] index(ubf_param_t[] params, List<ubf_param_t> table) {
    short[] out = new short[params == null ? 0 : params.length];
    for (int i = 0; i < out.length; i++) {
      table.add(params[i]);
      out[i] = (short) (table.size() - 1);
    }
    return out;
  }

  /** `capacity` is kept for the callers: the arrays now hold exactly their counts. */
  static ubf_hierarchy_t hierarchy(long id, String name, ubf_node_t[] nodes,
      ubf_condition_t[] conditions, int capacity) {
    ubf_hierarchy_t h = new ubf_hierarchy_t();
    h.header = new header_t();
    h.hierarchy_id = id;
    h.name = text(name);
    h.name_size = (byte) h.name.length;
    List<ubf_param_t> table = new ArrayList<>();
    for (ubf_node_t n : nodes) {
      n.params = index(PENDING.remove(n), table);
      n.param_count = (short) n.params.length;
    }
    for (ubf_condition_t c : conditions) {
      c.params = index(PENDING.remove(c), table);
      c.param_count = (short) c.params.length;
    }
    h.params = table.toArray(new ubf_param_t[0]);
    h.param_count = (short) h.params.length;
    h.node_count = (short) nodes.length;
    h.nodes = nodes;
    h.condition_count = (short) conditions.length;
    h.conditions = conditions;
    return h;
  }

  /**
   * Find/Get as dbhg_plan builds it from behaviors/lib.yaml (Table 6a), with Grab gated on
   * target-visible: utility_fusion over a motion group and a gripper/camera group.
   */
  static ubf_hierarchy_t findGet(long id) {
    ubf_node_t[] nodes = {
      node(true, -1, "utility_fusion", "root", 1, 0, 6, V | GRIPPER | CAMERA, new int[0]),
      node(true, 0, "highest_activation", "group-1", 1, 0, 6, V, new int[0]),
      node(false, 1, "approach_target", "LaserApproachTarget", 1, 0, 6, V, new int[0],
          param("color", "yellow"), param("sensor", "laser")),
      node(false, 1, "approach_target", "SonarApproachTarget", 1, 0, 5, V, new int[0]),
      node(false, 1, "coverage_explore", "LaserCoverageExplore", 1, 0, 3, V, new int[0],
          param("look_m", 4.0), param("max_speed_m_s", 0.6)),
      node(true, 0, "highest_activation", "group-2", 1, 0, 5, GRIPPER | CAMERA, new int[0]),
      node(false, 5, "grab", "Grab", 1, 0, 5, GRIPPER, new int[] {0, -1}),
      node(false, 5, "locate_target", "LocateTarget", 1, 0, 4, CAMERA, new int[0]),
    };
    ubf_condition_t[] conditions = {
      condition("target-visible", param("color", "yellow")), condition("carrying"),
      condition("not-carrying"),
    };
    return hierarchy(id, "Find/Get", nodes, conditions, ubf_hierarchy_t.MAX_NODES);
  }

  /** Deliver: highest_activation over two avoiders and GoToXYT (Table 6b). */
  static ubf_hierarchy_t deliver(long id) {
    ubf_node_t[] nodes = {
      node(true, -1, "highest_activation", "root", 2, 0, 7, V, new int[0]),
      node(false, 0, "around_obstacle", "LaserAroundObstacle", 2, 0, 7, V, new int[0]),
      node(false, 0, "around_obstacle", "SonarAroundObstacle", 2, 0, 4, V, new int[0]),
      node(false, 0, "go_to_xyt", "GoToXYT", 1, 3, 3, V, new int[0], param("x", 5.5),
          param("y", -5.5)),
    };
    ubf_condition_t[] conditions = {
      condition("desired-x-location", param("x", 5.5)), condition("desired-y-location"),
    };
    return hierarchy(id, "Deliver", nodes, conditions, ubf_hierarchy_t.MAX_NODES);
  }

  /**
   * A status of `h` as the controller fills it: storage of the capacity, counts of `h` (only the
   * first node_count and condition_count entries go on the wire).
   */
  static ubf_status_t status(ubf_hierarchy_t h, long tick, float[] votes, boolean[] gates,
      int[] winners, int[] conditions) {
    int capacity = ubf_hierarchy_t.MAX_NODES;
    ubf_status_t s = new ubf_status_t();
    s.header = new header_t();
    s.header.utime = tick * 100_000L;
    s.header.frame = tick;
    s.tick = tick;
    s.mode = ubf_status_t.MODE_LOCKSTEP;
    s.state = h == null ? ubf_status_t.STATE_ALL_STOP : ubf_status_t.STATE_RUNNING;
    s.hierarchy_id = h == null ? 0 : h.hierarchy_id;
    s.hierarchy_name = name(h == null ? "AllStop" : Vocabulary.text(h.name), 32);
    s.reject_detail = new byte[96];
    s.node_count = (short) votes.length;
    s.node_vote = Arrays.copyOf(votes, capacity);
    s.node_gate = Arrays.copyOf(gates, capacity);
    s.winner = new short[4];
    for (int c = 0; c < 4; c++) s.winner[c] = (short) winners[c];
    s.condition_count = (byte) conditions.length;
    s.condition_value = new byte[ubf_hierarchy_t.MAX_CONDITIONS];
    Arrays.fill(s.condition_value, ubf_status_t.COND_UNKNOWN);
    for (int i = 0; i < conditions.length; i++) s.condition_value[i] = (byte) conditions[i];
    return s;
  }

  /** Find/Get at a tick where the laser approach wins the motion and the camera locates. */
  static ubf_status_t findGetStatus(ubf_hierarchy_t h, long tick) {
    return status(h, tick, new float[] {6, 6, 6, 4, 3, 4, 0, 4},
        new boolean[] {true, true, true, true, true, true, false, true},
        new int[] {2, 2, -1, 7}, new int[] {0, 0, 1});
  }

  static dbhg_item_t item(long opId, String name, int status, long hierarchy, String arbiter,
      String[] behaviors, String[] ordering, String[] explanation) {
    dbhg_item_t it = new dbhg_item_t();
    it.op_id = opId;
    it.name = name;
    it.status = (byte) status;
    it.hierarchy_id = hierarchy;
    it.arbiter = arbiter;
    it.behavior_count = (short) behaviors.length;
    it.behaviors = behaviors;
    it.ordering_count = (short) ordering.length;
    it.ordering = ordering;
    it.explanation_count = (short) explanation.length;
    it.explanation = explanation;
    return it;
  }

  static dbhg_status_t queue(int state, long current, long hierarchy, String[] available,
      dbhg_item_t... items) {
    dbhg_status_t s = new dbhg_status_t();
    s.header = new header_t();
    s.executive_state = (byte) state;
    s.current_op_id = current;
    s.hierarchy_id = hierarchy;
    s.last_completed_op_id = -1;
    s.last_failed_op_id = -1;
    s.charge_pct = 87.25;
    s.available_count = (short) available.length;
    s.available_data = available;
    s.item_count = (short) items.length;
    s.items = items;
    return s;
  }
}
