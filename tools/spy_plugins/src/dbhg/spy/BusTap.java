package dbhg.spy;

import dbhg.ubf_hierarchy_t;
import java.io.IOException;
import java.util.function.Consumer;
import java.util.regex.Pattern;
import lcm.lcm.LCM;
import lcm.lcm.LCMDataInputStream;
import lcm.lcm.LCMSubscriber;

/**
 * The plugins' own LCM subscriptions, on the bus lcm-spy watches. lcm-spy hands a plugin only the
 * channel it was opened on, and the sequencer sends a hierarchy only until the controller echoes
 * it, so this listens to UBF_HIERARCHY from the moment lcm-spy instantiates the plugins.
 *
 * <p>The URL: the system property {@code dbhg.lcm.url} (tools/lcm-spy sets it), else lcm-spy's own
 * {@code --lcm-url=} argument, else LCM_DEFAULT_URL, else LCM's default.
 */
final class BusTap {
  static final String HIERARCHY_CHANNEL = "UBF_HIERARCHY";
  /** Hierarchies kept; a status names the running one, the others are for swaps back. */
  static final int CACHED_HIERARCHIES = 64;

  private static BusTap shared;

  final HierarchyCache hierarchies = new HierarchyCache(CACHED_HIERARCHIES);
  final String url;
  private final LCM lcm;
  private final String error;

  /** A message decoder (a generated type's DataInput constructor). */
  interface Decoder<T> {
    T decode(LCMDataInputStream in) throws IOException;
  }

  private BusTap(String url) {
    this.url = url;
    LCM opened = null;
    String why = null;
    try {
      opened = new LCM(url);
    } catch (IOException | RuntimeException e) {
      why = "cannot open LCM at " + url + ": " + e.getMessage();
      System.err.println("dbhg spy plugins: " + why);
    }
    lcm = opened;
    error = why;
    listen(HIERARCHY_CHANNEL, ubf_hierarchy_t::new, hierarchies::add);
  }

  /** The one tap of this process, opened on first use. */
  static synchronized BusTap shared() {
    if (shared == null) shared = new BusTap(resolveUrl());
    return shared;
  }

  /** The LCM instance (null when it could not be opened); tests publish through it on memq. */
  LCM lcm() {
    return lcm;
  }

  /** Why the bus could not be opened, or null. */
  String error() {
    return error;
  }

  /**
   * Decodes every message on `channel` (exactly that name) and hands it to `sink` on LCM's thread;
   * undecodable ones are counted by lcm-spy, skipped here. Close the result to stop.
   */
  <T> AutoCloseable listen(String channel, Decoder<T> decoder, Consumer<T> sink) {
    if (lcm == null) return () -> {};
    String regex = Pattern.quote(channel);
    LCMSubscriber sub = (LCM l, String ch, LCMDataInputStream in) -> {
      try {
        sink.accept(decoder.decode(in));
      } catch (IOException | RuntimeException e) {
        // Wrong type or truncated: lcm-spy shows the channel's errors; keep the last good one.
      }
    };
    lcm.subscribe(regex, sub);
    return () -> lcm.unsubscribe(regex, sub);
  }

  static String resolveUrl() {
    String url = System.getProperty("dbhg.lcm.url");
    if (url != null && !url.isEmpty()) return url;
    String command = System.getProperty("sun.java.command", "");
    for (String arg : command.split(" ")) {
      if (arg.startsWith("--lcm-url=")) return arg.substring("--lcm-url=".length());
    }
    url = System.getenv("LCM_DEFAULT_URL");
    return url == null || url.isEmpty() ? "udpm://239.255.76.67:7667" : url;
  }
}
