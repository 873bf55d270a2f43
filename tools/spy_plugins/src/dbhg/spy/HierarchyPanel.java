package dbhg.spy;

import java.awt.BasicStroke;
import java.awt.Color;
import java.awt.Graphics2D;
import java.util.ArrayList;
import java.util.Collections;
import java.util.List;

/**
 * The running hierarchy as a tree, one row per node: name, arbiter or behavior type, rank and
 * sequence step, the vote as a bar in the declared range, the gate and its terms, and the
 * controls it wins (highlighted). Above it the hierarchy, tick and counters, and why the robot
 * does what it does; below it the monitored conditions.
 */
final class HierarchyPanel extends ModelPanel<HierarchyModel> {
  private static final long serialVersionUID = 1L;
  private static final int ROW = 22;
  private static final int INDENT = 18;
  private static final int BAR = 140;
  static final Color ARBITER = new Color(0x6A, 0x1B, 0x9A);
  static final Color BEHAVIOR = new Color(0x00, 0x69, 0x5C);
  static final Color BAR_FILL = new Color(0x1E, 0x88, 0xE5);

  private List<String> history = Collections.emptyList();

  HierarchyPanel() {
    super("Waiting for UBF_STATUS...");
  }

  /** Shows `m` with the names of the hierarchies that ran since the view opened. */
  void show(HierarchyModel m, List<String> ran) {
    history = ran;
    show(m);
  }

  @Override
  int layout(Graphics2D g, int width, boolean paint) {
    int x = PAD;
    int inner = width - 2 * PAD;
    int y = PAD + g.getFontMetrics(title).getAscent();
    HierarchyModel m = model();
    if (m == null) {
      text(g, paint, notice, x, y, title, MUTED);
      return y + PAD;
    }
    // The hierarchy and the controller's state.
    int w = text(g, paint, m.hierarchyId == 0 ? "AllStop" : m.hierarchyName, x, y, title, INK);
    w += 10;
    w += text(g, paint, "hierarchy " + m.hierarchyId, x + w, y, plain, MUTED) + 10;
    Color stateColor = m.state.equals("RUNNING") ? GOOD : m.state.equals("STALE_STOP") ? BAD
        : UNKNOWN;
    pill(g, paint, m.state, x + w, y, stateColor, Color.WHITE, bold);
    y += lineHeight(g, title) + 2;
    y = paragraph(g, paint, String.format(java.util.Locale.ROOT,
        "tick %d   %s   frame %d   %s   tick p99 %.1f us", m.tick, m.time(), m.frame,
        m.lockstep ? "lockstep" : "real time", m.tickUsP99), x, y, inner, plain, INK);
    y = paragraph(g, paint, "hierarchies accepted " + m.accepted + ", rejected " + m.rejected
        + "   messages undecodable " + m.undecodableMessages + ", rejected "
        + m.rejectedMessages + "   deadline misses " + m.deadlineMisses + "   votes clamped "
        + m.votesClamped, x, y, inner, plain, INK);
    if (m.lastRejectedId != 0) {
      y = paragraph(g, paint, "last rejected hierarchy " + m.lastRejectedId + ": "
          + m.rejectReason + (m.rejectDetail.isEmpty() ? "" : " - " + m.rejectDetail), x, y,
          inner, plain, BAD);
    }
    y = paragraph(g, paint, "data needed: " + list(m.dataNeeded) + "   stale: "
        + list(m.dataStale) + "   off on purpose: " + list(m.dataOff), x, y, inner, plain,
        m.dataStale.isEmpty() ? INK : BAD);
    if (history.size() > 1) {
      y = paragraph(g, paint, "ran since this view opened: " + String.join(" > ", history), x, y,
          inner, plain, MUTED);
    }
    for (String warning : m.warnings) y = paragraph(g, paint, warning, x, y, inner, plain, WARN);

    // Why.
    y += 6;
    text(g, paint, "Why", x, y, bold, INK);
    y += lineHeight(g, bold);
    for (String line : m.explanation) {
      boolean winner = false;
      for (HierarchyModel.Node n : m.nodes) {
        winner |= !n.wins.isEmpty() && line.startsWith(n.name + " sets ");
      }
      y = paragraph(g, paint, line, x + 8, y, inner - 8, winner ? bold : plain,
          winner ? WINNER.darker() : INK);
    }

    // The tree.
    y += 8;
    int treeW = treeWidth(g, m, inner);
    int voteX = x + treeW + 12;
    int gateX = voteX + BAR + 125;
    int winX = gateX + 70;
    text(g, paint, "Tree (" + m.nodes.size() + " nodes)", x, y, bold, INK);
    text(g, paint, "vote this tick", voteX, y, bold, INK);
    text(g, paint, "gate", gateX, y, bold, INK);
    text(g, paint, "wins", winX, y, bold, INK);
    y += 4;
    if (paint) {
      g.setColor(RULE);
      g.drawLine(x, y, x + inner, y);
    }
    for (HierarchyModel.Node n : m.nodes) {
      int rowTop = y;
      boolean gated = !n.gates.isEmpty();
      int rowH = ROW + (gated ? lineHeight(g, small) : 0);
      if (paint && !n.wins.isEmpty()) {
        g.setColor(WINNER_ROW);
        g.fillRect(x, rowTop + 1, inner, rowH - 1);
        g.setColor(WINNER);
        g.fillRect(x, rowTop + 1, 4, rowH - 1);
      }
      int base = rowTop + ROW - 7;
      int nx = x + 8 + n.depth * INDENT;
      if (paint) connectors(g, n, x + 8, rowTop, rowH, base);
      boolean closed = Boolean.FALSE.equals(n.gateOpen);
      Color ink = closed ? MUTED : INK;
      int cx = nx;
      cx += pill(g, paint, n.arbiter ? "ARB" : "BEH", cx, base, n.arbiter ? ARBITER : BEHAVIOR,
          Color.WHITE, small) + 5;
      cx += text(g, paint, n.name, cx, base, bold, n.arbiter && n.onWinningPath()
          ? WINNER.darker() : ink) + 6;
      if (n.described) {
        cx += text(g, paint, n.type, cx, base, plain, MUTED) + 6;
        text(g, paint, "rank " + n.rank + "  seq " + n.seq, cx, base, small, MUTED);
      }
      if (!n.described) {
        text(g, paint, HierarchyModel.vote(n.vote) + "  (range unknown)", voteX, base, small, INK);
      } else if (!n.arbiter) {
        voteBar(g, paint, n.vote, n.voteMin, n.voteMax, voteX, base, BAR,
            n.wins.isEmpty() ? BAR_FILL : WINNER);
      } else {
        text(g, paint, "vote " + HierarchyModel.vote(n.vote), voteX, base, small, MUTED);
      }
      if (!n.arbiter && n.gateOpen != null) {
        pill(g, paint, n.gateOpen ? "open" : "closed", gateX, base, n.gateOpen ? GOOD : BAD,
            Color.WHITE, small);
      }
      if (!n.wins.isEmpty()) {
        pill(g, paint, String.join(", ", n.wins), winX, base, WINNER, Color.WHITE, bold);
      }
      if (gated) {
        int gx = nx + 20;
        int gy = base + lineHeight(g, small);
        gx += text(g, paint, "enable when", gx, gy, small, MUTED) + 6;
        for (HierarchyModel.Gate t : n.gates) {
          String s = t.condition + " = " + t.required;
          gx += pill(g, paint, s, gx, gy, t.holds() ? GOOD : truthColor(t.current, true),
              Color.WHITE, small) + 4;
        }
      }
      y += rowH;
    }
    if (paint) {
      g.setColor(RULE);
      g.drawLine(x, y, x + inner, y);
    }

    // Monitored conditions, as pills that wrap.
    y += lineHeight(g, bold) + 4;
    text(g, paint, "Conditions (" + m.conditions.size() + ")", x, y, bold, INK);
    y += lineHeight(g, small) + 8;
    int cx = x;
    for (HierarchyModel.Condition c : m.conditions) {
      String s = c.name + ": " + c.value.name().toLowerCase(java.util.Locale.ROOT)
          + (c.params.isEmpty() ? "" : " (" + String.join(", ", c.params) + ")");
      int pw = g.getFontMetrics(small).stringWidth(s) + 14;
      if (cx > x && cx + pw > x + inner) {
        cx = x;
        y += lineHeight(g, small) + 8;
      }
      cx += pill(g, paint, s, cx, y, truthColor(c.value, false), Color.WHITE, small) + 6;
    }
    return y + PAD + 4;
  }

  private static Color truthColor(HierarchyModel.Truth t, boolean failingGate) {
    if (t == HierarchyModel.Truth.UNKNOWN) return UNKNOWN;
    if (failingGate) return BAD;
    return t == HierarchyModel.Truth.TRUE ? GOOD : BAD;
  }

  /** The elbow to this node and the lines of ancestors that have later children. */
  private void connectors(Graphics2D g, HierarchyModel.Node n, int x0, int top, int h, int base) {
    if (n.depth == 0) return;
    g.setColor(n.onWinningPath() ? WINNER : MUTED);
    g.setStroke(new BasicStroke(1f));
    int mid = base - 4;
    for (int level = 1; level < n.depth; level++) {
      if (n.continues[level]) {
        int lx = x0 + (level - 1) * INDENT + 6;
        g.setColor(MUTED);
        g.drawLine(lx, top, lx, top + h);
      }
    }
    int ex = x0 + (n.depth - 1) * INDENT + 6;
    g.setColor(n.onWinningPath() ? WINNER : MUTED);
    g.drawLine(ex, top, ex, n.isLastSibling() ? mid : top + h);
    g.drawLine(ex, mid, x0 + n.depth * INDENT - 2, mid);
  }

  private int treeWidth(Graphics2D g, HierarchyModel m, int inner) {
    int widest = g.getFontMetrics(bold).stringWidth("Tree (000 nodes)");
    for (HierarchyModel.Node n : m.nodes) {
      int w = 8 + n.depth * INDENT + g.getFontMetrics(small).stringWidth("ARB") + 15
          + g.getFontMetrics(bold).stringWidth(n.name) + 6
          + g.getFontMetrics(plain).stringWidth(n.type) + 6
          + g.getFontMetrics(small).stringWidth("rank " + n.rank + "  seq " + n.seq);
      widest = Math.max(widest, w);
    }
    return Math.min(widest, Math.max(200, inner - BAR - 250));
  }

  private static String list(List<String> items) {
    return items.isEmpty() ? "none" : String.join(", ", new ArrayList<>(items));
  }
}
