package dbhg.spy;

import java.awt.BasicStroke;
import java.awt.Color;
import java.awt.Dimension;
import java.awt.Font;
import java.awt.FontMetrics;
import java.awt.Graphics;
import java.awt.Graphics2D;
import java.awt.Rectangle;
import java.awt.RenderingHints;
import java.awt.image.BufferedImage;
import java.util.ArrayList;
import java.util.Collections;
import java.util.List;
import javax.swing.JComponent;
import javax.swing.Scrollable;

/**
 * A view drawn from a model by one layout pass that both measures (for the preferred height at
 * the current width) and paints, so what is measured is what is drawn. Records the text of its
 * last paint, which the tests compare with the bus.
 */
abstract class ModelPanel<M> extends JComponent implements Scrollable {
  private static final long serialVersionUID = 1L;

  static final Color INK = new Color(0x21, 0x21, 0x21);
  static final Color MUTED = new Color(0x75, 0x75, 0x75);
  static final Color RULE = new Color(0xE0, 0xE0, 0xE0);
  static final Color GOOD = new Color(0x2E, 0x7D, 0x32);
  static final Color BAD = new Color(0xC6, 0x28, 0x28);
  static final Color UNKNOWN = new Color(0x9E, 0x9E, 0x9E);
  static final Color WARN = new Color(0xEF, 0x6C, 0x00);
  /** The winner highlight: a colour nothing else uses, so a screenshot test can look for it. */
  static final Color WINNER = new Color(0xFF, 0x8F, 0x00);
  static final Color WINNER_ROW = new Color(0xFF, 0xEC, 0xC8);
  static final Color ACCENT = new Color(0x15, 0x65, 0xC0);
  static final Color ACCENT_LIGHT = new Color(0xE3, 0xF2, 0xFD);
  static final int PAD = 10;
  static final int DEFAULT_WIDTH = 900;

  final Font plain = new Font(Font.SANS_SERIF, Font.PLAIN, 12);
  final Font bold = plain.deriveFont(Font.BOLD);
  final Font small = plain.deriveFont(11f);
  final Font title = plain.deriveFont(Font.BOLD, 15f);

  private final List<String> drawn = new ArrayList<>();
  private List<String> lastDrawn = Collections.emptyList();
  private transient M model;
  private transient M lastDrawnModel;
  /** Shown instead of a model before the first message (or when the bus cannot be opened). */
  String notice;

  ModelPanel(String notice) {
    this.notice = notice;
  }

  /** One pass over the model: measures when `paint` is false. Returns the height used. */
  abstract int layout(Graphics2D g, int width, boolean paint);

  /** Shows `m` (on Swing's thread). */
  void show(M m) {
    model = m;
    revalidate();
    repaint();
  }

  void notice(String s) {
    notice = s;
    repaint();
  }

  /** The model shown now, or null. */
  M model() {
    return model;
  }

  @Override
  protected void paintComponent(Graphics graphics) {
    Graphics2D g = (Graphics2D) graphics.create();
    try {
      hints(g);
      g.setColor(Color.WHITE);
      g.fillRect(0, 0, getWidth(), getHeight());
      drawn.clear();
      M m = model;
      layout(g, getWidth(), true);
      lastDrawn = Collections.unmodifiableList(new ArrayList<>(drawn));
      lastDrawnModel = m;
    } finally {
      g.dispose();
    }
  }

  /** The strings the last paint drew, in order. Call on Swing's thread. */
  List<String> drawnText() {
    return lastDrawn;
  }

  /** The model of the last paint. Call on Swing's thread. */
  M drawnModel() {
    return lastDrawnModel;
  }

  @Override
  public Dimension getPreferredSize() {
    int width = getWidth() > 0 ? getWidth() : DEFAULT_WIDTH;
    BufferedImage scratch = new BufferedImage(1, 1, BufferedImage.TYPE_INT_RGB);
    Graphics2D g = scratch.createGraphics();
    try {
      hints(g);
      return new Dimension(DEFAULT_WIDTH / 2, layout(g, width, false));
    } finally {
      g.dispose();
    }
  }

  @Override
  public void setBounds(int x, int y, int w, int h) {
    boolean wider = w != getWidth();
    super.setBounds(x, y, w, h);
    if (wider) revalidate();  // the wrapped height depends on the width
  }

  /** Paints this view at `width` into an image of its full height (off-screen). */
  BufferedImage render(int width) {
    setSize(width, 10);
    setSize(width, getPreferredSize().height);
    BufferedImage image = new BufferedImage(width, getHeight(), BufferedImage.TYPE_INT_RGB);
    Graphics2D g = image.createGraphics();
    try {
      paint(g);
    } finally {
      g.dispose();
    }
    return image;
  }

  private static void hints(Graphics2D g) {
    g.setRenderingHint(RenderingHints.KEY_ANTIALIASING, RenderingHints.VALUE_ANTIALIAS_ON);
    g.setRenderingHint(RenderingHints.KEY_TEXT_ANTIALIASING,
        RenderingHints.VALUE_TEXT_ANTIALIAS_ON);
  }

  /** Draws `s` with its baseline at y; returns its width. */
  int text(Graphics2D g, boolean paint, String s, int x, int y, Font f, Color c) {
    g.setFont(f);
    if (paint) {
      g.setColor(c);
      g.drawString(s, x, y);
      drawn.add(s);
    }
    return g.getFontMetrics().stringWidth(s);
  }

  /** A rounded label, its text's baseline at y; returns its width. */
  int pill(Graphics2D g, boolean paint, String s, int x, int y, Color fill, Color ink, Font f) {
    g.setFont(f);
    FontMetrics fm = g.getFontMetrics();
    int w = fm.stringWidth(s) + 10;
    if (paint) {
      g.setColor(fill);
      g.fillRoundRect(x, y - fm.getAscent() - 1, w, fm.getAscent() + fm.getDescent() + 3, 8, 8);
    }
    text(g, paint, s, x + 5, y, f, ink);
    return w;
  }

  /** A bar over [min, max] filled to v (clamped), with the value and range printed after it. */
  int voteBar(Graphics2D g, boolean paint, float v, float min, float max, int x, int y, int w,
      Color fill) {
    int h = 10;
    int top = y - h;
    if (paint) {
      g.setColor(RULE);
      g.fillRect(x, top, w, h);
      if (!Float.isNaN(v)) {
        // A one-value range (GoToXYT votes 3 in 3..3) is full when the vote is that value.
        float f = max > min ? Math.max(0f, Math.min(1f, (v - min) / (max - min)))
            : v >= max && v != 0 ? 1f : 0f;
        g.setColor(fill);
        g.fillRect(x, top, Math.round(f * w), h);
      }
      g.setColor(MUTED);
      g.setStroke(new BasicStroke(1f));
      g.drawRect(x, top, w, h);
    }
    String label = HierarchyModel.vote(v) + "  in " + HierarchyModel.vote(min) + ".."
        + HierarchyModel.vote(max);
    return w + 6 + text(g, paint, label, x + w + 6, y, small, INK);
  }

  /** Words of `s` in lines no wider than `width` at font f. */
  static List<String> wrap(Graphics2D g, String s, Font f, int width) {
    FontMetrics fm = g.getFontMetrics(f);
    List<String> lines = new ArrayList<>();
    StringBuilder line = new StringBuilder();
    for (String word : s.split(" ")) {
      String tryLine = line.length() == 0 ? word : line + " " + word;
      if (line.length() > 0 && fm.stringWidth(tryLine) > width) {
        lines.add(line.toString());
        line = new StringBuilder(word);
      } else {
        line = new StringBuilder(tryLine);
      }
    }
    if (line.length() > 0 || lines.isEmpty()) lines.add(line.toString());
    return lines;
  }

  /** Wrapped text from y (a baseline); returns the baseline after the last line. */
  int paragraph(Graphics2D g, boolean paint, String s, int x, int y, int width, Font f, Color c) {
    int step = g.getFontMetrics(f).getHeight();
    for (String line : wrap(g, s, f, Math.max(50, width))) {
      text(g, paint, line, x, y, f, c);
      y += step;
    }
    return y;
  }

  static int lineHeight(Graphics2D g, Font f) {
    return g.getFontMetrics(f).getHeight();
  }

  @Override
  public Dimension getPreferredScrollableViewportSize() {
    return getPreferredSize();
  }

  @Override
  public int getScrollableUnitIncrement(Rectangle visible, int orientation, int direction) {
    return 16;
  }

  @Override
  public int getScrollableBlockIncrement(Rectangle visible, int orientation, int direction) {
    return Math.max(16, visible.height - 32);
  }

  @Override
  public boolean getScrollableTracksViewportWidth() {
    return true;  // lines wrap to the window's width
  }

  @Override
  public boolean getScrollableTracksViewportHeight() {
    return false;
  }
}
