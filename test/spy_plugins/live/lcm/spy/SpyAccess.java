package lcm.spy;

import java.util.ArrayList;
import java.util.List;

/**
 * What a person does in lcm-spy, done from code: lives in package lcm.spy to reach Spy's
 * package-private plugin list and channels, and opens a plugin through Spy's own PluginStarter
 * (the path of the channel menu's entry and of a double-click).
 */
public final class SpyAccess {
  private SpyAccess() {}

  /** The plugins lcm-spy's class scan found and instantiated. */
  public static List<SpyPlugin> plugins(Spy spy) {
    return new ArrayList<>(spy.plugins);
  }

  /** The channel as lcm-spy sees it, or null before its first message. */
  public static ChannelData channel(Spy spy, String name) {
    synchronized (spy.channelList) {
      return spy.channelMap.get(name);
    }
  }

  /** Opens `plugin` on `cd` as lcm-spy's menu entry does (call on Swing's thread). */
  public static void open(Spy spy, SpyPlugin plugin, ChannelData cd) {
    spy.new PluginStarter(plugin, cd).getAction().actionPerformed(null);
  }
}
