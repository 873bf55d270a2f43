package dbhg.check;

import java.io.ByteArrayOutputStream;
import java.io.DataOutputStream;
import java.io.EOFException;
import java.lang.reflect.Field;
import java.util.Arrays;
import java.util.HashMap;
import java.util.Map;
import java.util.TreeMap;
import lcm.lcm.LCMEncodable;
import lcm.logging.Log;

/**
 * Decodes, in Java, every event of an lcm-logger log with the project's types, and checks that
 * re-encoding gives back the bytes the C++ publisher sent.
 *
 * <p>usage: LogCheck LOG EXPECTED_CHANNELS TYPE[,TYPE...]
 */
public final class LogCheck {
  private LogCheck() {}

  public static void main(String[] args) throws Exception {
    if (args.length != 3 && args.length != 4) {
      System.err.println(
          "usage: LogCheck LOG EXPECTED_CHANNELS TYPE[,TYPE...] [MIN_AUTHENTICATED]");
      System.exit(2);
    }
    // Events carrying the authentication trailer of docs/SECURITY.md after their LCM bytes.
    int minAuthenticated = args.length == 4 ? Integer.parseInt(args[3]) : 0;
    int authenticated = 0;
    int expectedChannels = Integer.parseInt(args[1]);
    Map<Long, Class<?>> byFingerprint = new HashMap<>();
    for (String t : args[2].split(",")) {
      Class<?> c = Class.forName("dbhg." + t);
      Field f = c.getField("LCM_FINGERPRINT");
      byFingerprint.put(f.getLong(null), c);
    }

    Log log = new Log(args[0], "r");
    Map<String, String> decodedChannels = new TreeMap<>();
    int events = 0;
    int errors = 0;
    while (true) {
      Log.Event ev;
      try {
        ev = log.readNext();
      } catch (EOFException eof) {
        break;
      }
      events++;
      long fp = 0;
      for (int i = 0; i < 8; i++) fp = (fp << 8) | (ev.data[i] & 0xFF);
      Class<?> c = byFingerprint.get(fp);
      if (c == null) {
        System.out.println("UNKNOWN fingerprint on " + ev.channel);
        errors++;
        continue;
      }
      try {
        LCMEncodable msg = (LCMEncodable) c.getConstructor(byte[].class).newInstance((Object) ev.data);
        ByteArrayOutputStream bytes = new ByteArrayOutputStream();
        msg.encode(new DataOutputStream(bytes));
        byte[] re = bytes.toByteArray();
        boolean same = Arrays.equals(re, ev.data);
        // The decoder ignored a trailer: the rest must be exactly one, magic "DBA1" first.
        boolean trailer = !same && ev.data.length == re.length + 48
            && Arrays.equals(re, Arrays.copyOf(ev.data, re.length))
            && ev.data[re.length] == 'D' && ev.data[re.length + 1] == 'B'
            && ev.data[re.length + 2] == 'A' && ev.data[re.length + 3] == '1';
        if (!same && !trailer) {
          System.out.println("MISMATCH: " + ev.channel + " re-encodes differently");
          errors++;
          continue;
        }
        if (trailer) authenticated++;
        decodedChannels.put(ev.channel, c.getSimpleName());
      } catch (Exception e) {
        System.out.println("DECODE ERROR on " + ev.channel + ": " + e);
        errors++;
      }
    }
    log.close();
    for (Map.Entry<String, String> e : decodedChannels.entrySet()) {
      System.out.printf("%-16s %s%n", e.getKey(), e.getValue());
    }
    boolean pass = errors == 0 && decodedChannels.size() >= expectedChannels
        && authenticated >= minAuthenticated;
    System.out.println((pass ? "PASS" : "FAIL") + ": " + events + " events, " + decodedChannels.size()
        + " channels decoded, " + errors + " errors, " + authenticated
        + " with an authentication trailer");
    System.exit(pass ? 0 : 1);
  }
}
