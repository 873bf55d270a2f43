package dbhg.spy;

import java.awt.Dimension;
import java.awt.GraphicsEnvironment;
import java.awt.Rectangle;
import java.awt.Window;
import java.awt.event.WindowAdapter;
import java.awt.event.WindowEvent;
import java.beans.PropertyVetoException;
import java.util.ArrayList;
import java.util.List;
import java.util.function.Consumer;
import javax.swing.JDesktopPane;
import javax.swing.JFrame;
import javax.swing.JInternalFrame;
import javax.swing.JScrollPane;
import javax.swing.SwingUtilities;
import javax.swing.Timer;
import javax.swing.event.InternalFrameAdapter;
import javax.swing.event.InternalFrameEvent;

/**
 * A plugin view inside the desktop pane lcm-spy gives it: one maximized internal frame with the
 * panel in a scroll pane, fed from its channel on the bus, refreshed every REFRESH_MS while open,
 * and the window grown to `size` (lcm-spy opens plugin windows at 500 x 400). Closing the frame
 * or the window unsubscribes it. Keeps the views open now, for the tests.
 */
final class ViewWindow {
  static final int REFRESH_MS = 100;
  private static final List<Object> OPEN = new ArrayList<>();

  private ViewWindow() {}

  /**
   * Opens `view` (shown by `panel`, refreshed by `refresh`) with the messages of `channel`
   * decoded by `decoder` and handed to `sink` on LCM's thread.
   */
  static <T> JInternalFrame open(JDesktopPane desktop, String title, Object view,
      ModelPanel<?> panel, Dimension size, Runnable refresh, String channel,
      BusTap.Decoder<T> decoder, Consumer<T> sink) {
    BusTap bus = BusTap.shared();
    if (bus.error() != null) panel.notice(bus.error());
    AutoCloseable sub = bus.listen(channel, decoder, sink);
    synchronized (OPEN) {
      OPEN.add(view);
    }
    AutoCloseable subscription = () -> {
      sub.close();
      synchronized (OPEN) {
        OPEN.remove(view);
      }
    };
    JInternalFrame frame = new JInternalFrame(title, true, true, true, true);
    JScrollPane scroll = new JScrollPane(panel);
    scroll.getVerticalScrollBar().setUnitIncrement(16);
    frame.add(scroll);
    frame.setBounds(0, 0, Math.max(desktop.getWidth(), 400), Math.max(desktop.getHeight(), 300));
    desktop.add(frame);
    frame.setVisible(true);
    try {
      frame.setMaximum(true);  // follows the window's size
    } catch (PropertyVetoException e) {
      // stays at its bounds
    }
    Timer timer = new Timer(REFRESH_MS, e -> refresh.run());
    Runnable stop = () -> {
      timer.stop();
      try {
        subscription.close();
      } catch (Exception e) {
        // the subscription is gone either way
      }
    };
    frame.addInternalFrameListener(new InternalFrameAdapter() {
      @Override
      public void internalFrameClosed(InternalFrameEvent e) {
        stop.run();
      }
    });
    SwingUtilities.invokeLater(() -> {
      Window w = SwingUtilities.getWindowAncestor(desktop);
      if (w == null) return;
      if (w instanceof JFrame) {
        ((JFrame) w).setTitle(title);
        ((JFrame) w).setDefaultCloseOperation(JFrame.DISPOSE_ON_CLOSE);
      }
      w.addWindowListener(new WindowAdapter() {
        @Override
        public void windowClosed(WindowEvent e) {
          stop.run();
        }
      });
      Rectangle screen = GraphicsEnvironment.getLocalGraphicsEnvironment().getMaximumWindowBounds();
      int width = Math.min(Math.max(w.getWidth(), size.width), screen.width);
      int height = Math.min(Math.max(w.getHeight(), size.height), screen.height);
      w.setSize(width, height);
    });
    refresh.run();
    timer.start();
    return frame;
  }

  /** The views of that class open now, oldest first. */
  static <V> List<V> open(Class<V> kind) {
    List<V> out = new ArrayList<>();
    synchronized (OPEN) {
      for (Object v : OPEN) {
        if (kind.isInstance(v)) out.add(kind.cast(v));
      }
    }
    return out;
  }
}
