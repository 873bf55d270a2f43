package dbhg.spy;

import java.awt.Color;
import java.awt.Graphics2D;

/**
 * The Behavior Executive's dispatch queue: its state in one sentence, the resources available
 * (each data source of the vocabulary, available or not), and one card per item with its status,
 * hierarchy, arbiter, behaviors, orderings and explanation.
 */
final class QueuePanel extends ModelPanel<QueueModel> {
  private static final long serialVersionUID = 1L;

  QueuePanel() {
    super("Waiting for DBHG_STATUS...");
  }

  static Color statusColor(String status) {
    switch (status) {
      case "RUNNING":
        return ACCENT;
      case "COMPLETE":
        return GOOD;
      case "FAILED":
      case "PLAN_FAILED":
        return BAD;
      case "DISPATCHED":
      case "PLANNED":
        return WARN;
      default:
        return UNKNOWN;
    }
  }

  @Override
  int layout(Graphics2D g, int width, boolean paint) {
    int x = PAD;
    int inner = width - 2 * PAD;
    int y = PAD + g.getFontMetrics(title).getAscent();
    QueueModel m = model();
    if (m == null) {
      text(g, paint, notice, x, y, title, MUTED);
      return y + PAD;
    }
    int w = text(g, paint, "Dispatch queue", x, y, title, INK) + 10;
    pill(g, paint, m.executiveState, x + w, y, m.executiveState.equals("ALL_STOP") ? BAD : ACCENT,
        Color.WHITE, bold);
    y += lineHeight(g, title) + 2;
    y = paragraph(g, paint, m.summary, x, y, inner, bold, INK);
    y = paragraph(g, paint, "current OP " + id(m.currentOpId) + "   hierarchy "
        + m.hierarchyId + "   last complete " + id(m.lastCompletedOpId) + "   last failed "
        + id(m.lastFailedOpId) + "   policy " + m.policy + "   charge " + m.charge(), x, y,
        inner, plain, INK);
    y += 4;
    int cx = x + text(g, paint, "resources available", x, y, plain, INK) + 8;
    for (String d : Vocabulary.DATA) {
      boolean on = m.available.contains(d);
      cx += pill(g, paint, d, cx, y, on ? GOOD : RULE, on ? Color.WHITE : MUTED, small) + 4;
    }
    for (String d : m.available) {  // any the vocabulary does not know
      if (!java.util.Arrays.asList(Vocabulary.DATA).contains(d)) {
        cx += pill(g, paint, d, cx, y, GOOD, Color.WHITE, small) + 4;
      }
    }
    y += lineHeight(g, plain) + 10;
    text(g, paint, "Items (" + m.items.size() + ")", x, y, bold, INK);
    y += 8;
    for (QueueModel.Item it : m.items) y = card(g, paint, it, x, y, inner);
    return y + PAD;
  }

  private int card(Graphics2D g, boolean paint, QueueModel.Item it, int x, int top, int inner) {
    int y = top + 6 + g.getFontMetrics(bold).getAscent() + 4;
    int body = x + 12;
    int bodyW = inner - 24;
    // Measure first, so the card's background can go under the text.
    int bottom = cardText(g, false, it, body, y, bodyW) + 2;
    if (paint) {
      g.setColor(it.current ? ACCENT_LIGHT : new Color(0xFA, 0xFA, 0xFA));
      g.fillRoundRect(x, top + 4, inner, bottom - top - 4, 10, 10);
      g.setColor(it.current ? ACCENT : RULE);
      g.drawRoundRect(x, top + 4, inner, bottom - top - 4, 10, 10);
    }
    cardText(g, paint, it, body, y, bodyW);
    return bottom + 4;
  }

  private int cardText(Graphics2D g, boolean paint, QueueModel.Item it, int x, int y, int w) {
    int cx = x + pill(g, paint, it.status, x, y, statusColor(it.status), Color.WHITE, bold) + 8;
    text(g, paint, "OP " + it.opId + "  " + it.name, cx, y, bold, INK);
    y += lineHeight(g, bold) + 2;
    String plan = (it.hierarchyId != 0 ? "hierarchy " + it.hierarchyId + "   " : "")
        + (it.arbiter.isEmpty() ? "" : "arbiter " + it.arbiter);
    if (!plan.isEmpty()) y = paragraph(g, paint, plan, x, y, w, plain, MUTED);
    if (!it.behaviors.isEmpty()) {
      y = paragraph(g, paint, "behaviors: " + String.join(", ", it.behaviors), x, y, w, plain, INK);
    }
    if (!it.ordering.isEmpty()) {
      y = paragraph(g, paint, "ordering: " + String.join(", ", it.ordering), x, y, w, small, MUTED);
    }
    for (String e : it.explanation) {
      y = paragraph(g, paint, (it.failed() ? "why it failed: " : "note: ") + e, x, y, w, plain,
          it.failed() ? BAD : MUTED);
    }
    return y;
  }

  private static String id(long id) {
    return id < 0 ? "none" : Long.toString(id);
  }
}
