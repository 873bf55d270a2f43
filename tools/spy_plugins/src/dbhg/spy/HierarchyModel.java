package dbhg.spy;

import dbhg.ubf_condition_t;
import dbhg.ubf_gate_t;
import dbhg.ubf_hierarchy_t;
import dbhg.ubf_node_t;
import dbhg.ubf_param_t;
import dbhg.ubf_status_t;
import java.util.ArrayList;
import java.util.Collections;
import java.util.LinkedHashMap;
import java.util.List;
import java.util.Locale;
import java.util.Map;

/**
 * What the hierarchy view shows, built from one UBF_STATUS and the UBF_HIERARCHY whose id it
 * names (null when that message was not seen): the tree in drawing order, each node's vote,
 * gate and wins, the monitored conditions, the counters, and the "why" lines. Pure data: no
 * Swing, no bus. Every count comes from the messages (clamped to their arrays), none is fixed.
 */
public final class HierarchyModel {
  /** A monitored condition's value as the controller reports it. */
  public enum Truth {
    TRUE,
    FALSE,
    UNKNOWN;

    static Truth of(int code) {
      if (code == ubf_status_t.COND_TRUE) return TRUE;
      if (code == ubf_status_t.COND_FALSE) return FALSE;
      return UNKNOWN;
    }
  }

  /** One term of a node's enable_when: the condition must have the required value. */
  public static final class Gate {
    public final String condition;
    public final boolean required;
    public final Truth current;

    Gate(String condition, boolean required, Truth current) {
      this.condition = condition;
      this.required = required;
      this.current = current;
    }

    public boolean holds() {
      return current == (required ? Truth.TRUE : Truth.FALSE);
    }

    @Override
    public String toString() {
      return condition + " = " + required + " (is " + current.name().toLowerCase(Locale.ROOT) + ")";
    }
  }

  /** A condition the running hierarchy asks the controller to evaluate. */
  public static final class Condition {
    public final String name;
    public final Truth value;
    public final List<String> params;

    Condition(String name, Truth value, List<String> params) {
      this.name = name;
      this.value = value;
      this.params = params;
    }
  }

  /** One node of the tree, in drawing (pre-)order. */
  public static final class Node {
    public final int index;
    public final int parent;
    public final int depth;
    public final boolean arbiter;
    public final String type;
    public final String name;
    public final int rank;
    public final int seq;
    public final float voteMin;
    public final float voteMax;
    /** Vote after gating this tick; NaN when the status carries none for this node. */
    public final float vote;
    /** Whether enable_when holds this tick; null when the status carries none. */
    public final Boolean gateOpen;
    public final List<String> controls;
    public final List<Gate> gates;
    public final List<String> params;
    /** Controls this node wins this tick (a behavior's, from the status's winner field). */
    public final List<String> wins = new ArrayList<>();
    /** Whether the hierarchy message described this node (else only its index is known). */
    public final boolean described;
    /** For each level 1..depth, whether the ancestor at that level has later siblings. */
    final boolean[] continues;
    boolean lastSibling = true;
    boolean onWinningPath;

    Node(int index, int parent, int depth, ubf_node_t msg, ubf_hierarchy_t h, List<Gate> gates,
        float vote, Boolean gateOpen, boolean[] continues) {
      this.described = msg != null;
      if (msg == null) msg = anonymous(index);
      this.index = index;
      this.parent = parent;
      this.depth = depth;
      this.arbiter = msg.kind == ubf_node_t.KIND_ARBITER;
      this.type = Vocabulary.text(msg.type);
      this.name = Vocabulary.text(msg.name);
      this.rank = msg.rank;
      this.seq = msg.seq;
      this.voteMin = msg.vote_min;
      this.voteMax = msg.vote_max;
      this.vote = vote;
      this.gateOpen = gateOpen;
      this.controls = Vocabulary.bits(msg.controls & 0xff, Vocabulary.CONTROLS);
      this.gates = gates;
      this.params = h == null ? Collections.emptyList() : params(msg.params, msg.param_count, h);
      this.continues = continues;
    }

    /** Whether some control is won by this node or, for an arbiter, by a node below it. */
    public boolean onWinningPath() {
      return onWinningPath;
    }

    public boolean isLastSibling() {
      return lastSibling;
    }

    /** The terms of enable_when that do not hold now. */
    public List<Gate> failingGates() {
      List<Gate> out = new ArrayList<>();
      for (Gate g : gates) {
        if (!g.holds()) out.add(g);
      }
      return out;
    }
  }

  public final long hierarchyId;
  public final String hierarchyName;
  /** Whether the UBF_HIERARCHY the status names was seen (so nodes carry names and types). */
  public final boolean known;
  public final long tick;
  public final long utimeUs;
  public final long frame;
  public final boolean lockstep;
  public final String state;
  public final long accepted;
  public final long rejected;
  public final long lastRejectedId;
  public final String rejectReason;
  public final String rejectDetail;
  public final long undecodableMessages;
  public final long rejectedMessages;
  public final long deadlineMisses;
  public final long votesClamped;
  public final float tickUsP99;
  public final List<String> dataNeeded;
  public final List<String> dataStale;
  public final List<String> dataOff;
  public final List<Node> nodes;
  public final List<Condition> conditions;
  /** Per control (status order), the winning node's name, or null when nothing sets it. */
  public final List<String> winners;
  /** Inconsistencies between the two messages, said plainly. */
  public final List<String> warnings;
  /** Why the robot does what it does, one sentence a line. */
  public final List<String> explanation;

  private HierarchyModel(ubf_hierarchy_t h, ubf_status_t s) {
    hierarchyId = s.hierarchy_id;
    hierarchyName = Vocabulary.text(s.hierarchy_name);
    known = h != null && h.hierarchy_id == s.hierarchy_id && s.hierarchy_id != 0;
    tick = s.tick;
    utimeUs = s.header == null ? 0 : s.header.utime;
    frame = s.header == null ? 0 : s.header.frame;
    lockstep = s.mode == ubf_status_t.MODE_LOCKSTEP;
    state = Vocabulary.controllerState(s.state);
    accepted = s.hierarchies_accepted;
    rejected = s.hierarchies_rejected;
    lastRejectedId = s.last_rejected_id;
    rejectReason = Vocabulary.rejectReason(s.reject_reason);
    rejectDetail = Vocabulary.text(s.reject_detail);
    undecodableMessages = s.undecodable_messages;
    rejectedMessages = s.rejected_messages;
    deadlineMisses = s.deadline_misses;
    votesClamped = s.votes_clamped;
    tickUsP99 = s.tick_us_p99;
    dataNeeded = Vocabulary.bits(s.data_mask, Vocabulary.DATA);
    dataStale = Vocabulary.bits(s.stale_mask, Vocabulary.DATA);
    dataOff = Vocabulary.bits(s.off_mask, Vocabulary.DATA);

    List<String> warn = new ArrayList<>();
    int statusNodes = count(s.node_count, Math.min(length(s.node_vote), length(s.node_gate)));
    int statusConditions = count(s.condition_count, length(s.condition_value));
    List<Condition> conds = new ArrayList<>();
    List<Node> drawn = new ArrayList<>();
    if (known) {
      int hc = count(h.condition_count, length(h.conditions));
      for (int i = 0; i < hc; i++) {
        ubf_condition_t c = h.conditions[i];
        Truth v = i < statusConditions ? Truth.of(s.condition_value[i]) : Truth.UNKNOWN;
        conds.add(new Condition(Vocabulary.text(c.name), v, params(c.params, c.param_count, h)));
      }
      if (statusConditions != hc) {
        warn.add("the status reports " + statusConditions + " conditions, the hierarchy has " + hc);
      }
      int hn = count(h.node_count, length(h.nodes));
      if (statusNodes != hn) {
        warn.add("the status reports " + statusNodes + " nodes, the hierarchy has " + hn);
      }
      buildTree(h, hn, s, statusNodes, conds, drawn, warn);
    } else if (s.hierarchy_id != 0) {
      warn.add("UBF_HIERARCHY " + s.hierarchy_id + " was not seen since lcm-spy started: nodes "
          + "are shown by index until the next hierarchy is dispatched");
      for (int i = 0; i < statusNodes; i++) {
        drawn.add(new Node(i, -1, 0, null, null, Collections.emptyList(), s.node_vote[i],
            s.node_gate[i], new boolean[0]));
      }
      for (int i = 0; i < statusConditions; i++) {
        conds.add(new Condition("condition " + i, Truth.of(s.condition_value[i]),
            Collections.emptyList()));
      }
    }

    Node[] byIndex = new Node[maxIndex(drawn) + 1];
    for (Node n : drawn) byIndex[n.index] = n;
    List<String> win = new ArrayList<>();
    int controls = length(s.winner);
    for (int c = 0; c < controls; c++) {
      int w = s.winner[c];
      if (w >= 0 && w < byIndex.length && byIndex[w] != null) {
        Node n = byIndex[w];
        n.wins.add(Vocabulary.control(c));
        win.add(n.name);
        for (Node a = n; a != null; a = a.parent >= 0 ? byIndex[a.parent] : null) {
          a.onWinningPath = true;
        }
      } else {
        if (w >= 0) warn.add(Vocabulary.control(c) + "'s winner " + w + " is not a node");
        win.add(null);
      }
    }
    nodes = Collections.unmodifiableList(drawn);
    conditions = Collections.unmodifiableList(conds);
    winners = Collections.unmodifiableList(win);
    warnings = Collections.unmodifiableList(warn);
    explanation = Collections.unmodifiableList(explain());
  }

  /**
   * The model of `status` with `hierarchy`, which is used only when its id is the one the status
   * names (pass null when that message was not seen).
   */
  public static HierarchyModel of(ubf_hierarchy_t hierarchy, ubf_status_t status) {
    if (status == null) throw new IllegalArgumentException("no UBF_STATUS");
    return new HierarchyModel(hierarchy, status);
  }

  /** The first node of that name in drawing order, or null. */
  public Node node(String name) {
    for (Node n : nodes) {
      if (n.name.equals(name)) return n;
    }
    return null;
  }

  /** The tick time [s]: sim time in lockstep, the wall clock otherwise. */
  public double timeS() {
    return utimeUs / 1e6;
  }

  /** The tick time as the view prints it: sim seconds, or the wall clock's UTC time of day. */
  public String time() {
    if (lockstep) return String.format(Locale.ROOT, "sim %.3f s", timeS());
    return java.time.format.DateTimeFormatter.ofPattern("HH:mm:ss.SSS 'UTC'", Locale.ROOT)
        .format(java.time.Instant.ofEpochMilli(utimeUs / 1000).atZone(java.time.ZoneOffset.UTC));
  }

  private void buildTree(ubf_hierarchy_t h, int hn, ubf_status_t s, int statusNodes,
      List<Condition> conds, List<Node> out, List<String> warn) {
    List<List<Integer>> children = new ArrayList<>();
    List<Integer> roots = new ArrayList<>();
    for (int i = 0; i < hn; i++) children.add(new ArrayList<>());
    for (int i = 0; i < hn; i++) {
      int p = h.nodes[i].parent;
      if (i == 0 && p != -1) warn.add("the root names parent " + p);
      if (i > 0 && (p < 0 || p >= i)) {
        warn.add("node " + i + " names parent " + p + ", not an earlier node: drawn at the top");
        p = -1;
      }
      if (i == 0 || p < 0) {
        roots.add(i);
      } else {
        children.get(p).add(i);
      }
    }
    for (int r = 0; r < roots.size(); r++) {
      visit(h, roots.get(r), -1, 0, r == roots.size() - 1, new boolean[0], children, s,
          statusNodes, conds, out);
    }
  }

  private void visit(ubf_hierarchy_t h, int i, int parent, int depth, boolean last,
      boolean[] continues, List<List<Integer>> children, ubf_status_t s, int statusNodes,
      List<Condition> conds, List<Node> out) {
    ubf_node_t msg = h.nodes[i];
    List<Gate> gates = new ArrayList<>();
    int gc = count(msg.gate_count, length(msg.gates));
    for (int g = 0; g < gc; g++) {
      ubf_gate_t term = msg.gates[g];
      boolean inRange = term.condition >= 0 && term.condition < conds.size();
      String name = inRange ? conds.get(term.condition).name : "condition #" + term.condition;
      Truth now = inRange ? conds.get(term.condition).value : Truth.UNKNOWN;
      gates.add(new Gate(name, term.value, now));
    }
    float vote = i < statusNodes ? s.node_vote[i] : Float.NaN;
    Boolean gate = i < statusNodes ? Boolean.valueOf(s.node_gate[i]) : null;
    Node node = new Node(i, parent, depth, msg, h, Collections.unmodifiableList(gates), vote,
        gate, continues);
    node.lastSibling = last;
    out.add(node);
    List<Integer> kids = children.get(i);
    boolean[] next = java.util.Arrays.copyOf(continues, continues.length + 1);
    next[continues.length] = !last;
    for (int k = 0; k < kids.size(); k++) {
      visit(h, kids.get(k), i, depth + 1, k == kids.size() - 1, next, children, s, statusNodes,
          conds, out);
    }
  }

  private List<String> explain() {
    List<String> out = new ArrayList<>();
    if (hierarchyId == 0) {
      out.add("No hierarchy runs: the controller's built-in AllStop holds the robot still.");
    }
    if (state.equals("STALE_STOP")) {
      out.add("Stopped: data the hierarchy needs is older than the limit ("
          + String.join(", ", dataStale) + "), so the velocity is forced to zero.");
    }
    Map<Node, List<String>> byWinner = new LinkedHashMap<>();
    List<String> unset = new ArrayList<>();
    for (Node n : nodes) {
      if (!n.wins.isEmpty()) byWinner.put(n, n.wins);
    }
    for (int c = 0; c < winners.size(); c++) {
      if (winners.get(c) == null) unset.add(Vocabulary.control(c));
    }
    for (Map.Entry<Node, List<String>> e : byWinner.entrySet()) {
      Node n = e.getKey();
      out.add(n.name + " sets " + String.join(", ", e.getValue()) + (n.described ? " (rank "
          + n.rank + ", vote " + vote(n.vote) + " in " + vote(n.voteMin) + ".." + vote(n.voteMax)
          + ")" : " (vote " + vote(n.vote) + ")"));
    }
    if (hierarchyId != 0 && !unset.isEmpty()) {
      out.add("Nothing sets " + String.join(", ", unset) + ".");
    }
    for (Node n : nodes) {
      if (n.arbiter || !n.wins.isEmpty() || !n.described) continue;
      if (Boolean.FALSE.equals(n.gateOpen)) {
        List<String> why = new ArrayList<>();
        for (Gate g : n.failingGates()) why.add(g.toString());
        out.add(n.name + " waits for its gate"
            + (why.isEmpty() ? "" : ": " + String.join(", ", why)));
      } else if (n.vote > 0) {
        List<String> lost = new ArrayList<>();
        for (String c : n.controls) {
          int ci = indexOf(c);
          if (ci >= 0 && ci < winners.size() && winners.get(ci) != null) {
            lost.add(c + " to " + winners.get(ci));
          }
        }
        if (!lost.isEmpty()) {
          out.add(n.name + " (rank " + n.rank + ", vote " + vote(n.vote) + ") loses "
              + String.join(", ", lost));
        }
      } else if (n.vote == 0 && Boolean.TRUE.equals(n.gateOpen)) {
        out.add(n.name + " votes 0: out of its context");
      }
    }
    if (lastRejectedId != 0) {
      out.add("Last rejected hierarchy " + lastRejectedId + ": " + rejectReason
          + (rejectDetail.isEmpty() ? "" : " (" + rejectDetail + ")"));
    }
    return out;
  }

  /** A node the status counts but no hierarchy message describes: its index is all we know. */
  private static ubf_node_t anonymous(int index) {
    ubf_node_t n = new ubf_node_t();
    n.kind = ubf_node_t.KIND_BEHAVIOR;
    n.name = ("node " + index).getBytes(java.nio.charset.StandardCharsets.UTF_8);
    n.type = new byte[0];
    n.name_size = (byte) n.name.length;
    n.params = new short[0];
    n.gates = new dbhg.ubf_gate_t[0];
    n.vote_min = Float.NaN;
    n.vote_max = Float.NaN;
    return n;
  }

  private static int indexOf(String control) {
    for (int i = 0; i < Vocabulary.CONTROLS.length; i++) {
      if (Vocabulary.CONTROLS[i].equals(control)) return i;
    }
    return -1;
  }

  /** A vote as the view prints it. */
  public static String vote(float v) {
    return Float.isNaN(v) ? "?" : String.format(Locale.ROOT, "%.2f", v);
  }

  /** The parameters a node or condition names by index into the hierarchy's table. */
  static List<String> params(short[] indexes, int declared, ubf_hierarchy_t h) {
    List<String> out = new ArrayList<>();
    int n = count(declared, indexes == null ? 0 : indexes.length);
    int table = count(h.param_count, length(h.params));
    for (int i = 0; i < n; i++) {
      int k = indexes[i];
      if (k < 0 || k >= table) {
        out.add("parameter #" + k + " (not in the hierarchy's table)");
        continue;
      }
      ubf_param_t p = h.params[k];
      String value = p.is_text ? Vocabulary.text(p.text) : number(p.value);
      out.add(Vocabulary.text(p.name) + "=" + value);
    }
    return Collections.unmodifiableList(out);
  }

  /** A parameter value in at most 6 significant digits, without trailing zeros. */
  static String number(double v) {
    if (Double.isNaN(v) || Double.isInfinite(v)) return Double.toString(v);
    return new java.math.BigDecimal(String.format(Locale.ROOT, "%.6g", v)).stripTrailingZeros()
        .toPlainString();
  }

  private static int maxIndex(List<Node> nodes) {
    int m = -1;
    for (Node n : nodes) m = Math.max(m, n.index);
    return m;
  }

  /** A declared count clamped into [0, the array's length]. */
  static int count(int declared, int arrayLength) {
    return Math.max(0, Math.min(declared, arrayLength));
  }

  static int length(Object array) {
    return array == null ? 0 : java.lang.reflect.Array.getLength(array);
  }
}
