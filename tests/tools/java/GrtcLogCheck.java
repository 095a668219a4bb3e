// Decodes every GRTC event of LCM logs through the Java classes of
// grtc_msgs.jar, the jar lcm-spy loads (scripts/spy.sh): the test that the jar
// reads what the C++ processes send (tests/tools/spy_types_test.sh).
//
//   java -cp grtc_msgs.jar:lcm.jar:CLASSES GrtcLogCheck README.md LOG...
//
// README.md is lcmtypes/README.md: its channel table says which type each
// channel carries. For each event on a GRTC_ channel: the channel is in the
// table, the first 8 bytes are that type's fingerprint, the class decodes the
// bytes, and encoding the decoded object again gives back exactly the bytes
// before any lab-key tag (8 bytes "GRTC-MAC" and 32 of HMAC, which LCM's
// decoders leave unread). Every type of the table must occur at least once.
// Prints one line per type. Exit codes: 0 every check held, 1 a check failed
// (one line each on stderr), 2 bad input (usage, a file that cannot be read).
import java.io.ByteArrayOutputStream;
import java.io.DataOutputStream;
import java.io.EOFException;
import java.io.IOException;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Paths;
import java.util.Arrays;
import java.util.Map;
import java.util.TreeMap;
import java.util.TreeSet;
import java.util.regex.Matcher;
import java.util.regex.Pattern;
import lcm.lcm.LCMEncodable;
import lcm.logging.Log;

public class GrtcLogCheck {
  static final byte[] TAG_MAGIC = "GRTC-MAC".getBytes(StandardCharsets.US_ASCII);
  static final int TAG_BYTES = 40;
  static final int MAX_ERRORS_SHOWN = 20;

  static final class Seen {
    long messages, signed;
    TreeSet<String> channels = new TreeSet<>();
    String example = "";
  }

  static int errors = 0;

  static void error(String what) {
    if (++errors <= MAX_ERRORS_SHOWN) System.err.println("GrtcLogCheck: " + what);
  }

  public static void main(String[] args) {
    if (args.length < 2) {
      System.err.println("usage: GrtcLogCheck LCMTYPES_README.md LOG...");
      System.exit(2);
    }
    Map<String, String> typeOf = new TreeMap<>();  // channel -> type name
    try {
      // | `GRTC_SCENE` | `scene_t` | ...  (a channel may be followed by its flag in parentheses)
      Pattern row = Pattern.compile("^\\| `(GRTC_[A-Z0-9_]+)`[^|]*\\| `([a-z0-9_]+)` \\|");
      for (String line : Files.readAllLines(Paths.get(args[0]), StandardCharsets.UTF_8)) {
        Matcher m = row.matcher(line);
        if (m.find()) typeOf.put(m.group(1), m.group(2));
      }
    } catch (IOException e) {
      System.err.println("GrtcLogCheck: " + args[0] + ": cannot read: " + e.getMessage());
      System.exit(2);
    }
    if (typeOf.isEmpty()) {
      System.err.println("GrtcLogCheck: " + args[0] + ": no channel table (| `GRTC_...` | `type_t` |)");
      System.exit(2);
    }
    Map<String, Class<?>> classOf = new TreeMap<>();
    Map<String, Long> fingerprintOf = new TreeMap<>();
    for (String type : new TreeSet<>(typeOf.values())) {
      try {
        Class<?> c = Class.forName("grtc_msgs." + type);
        classOf.put(type, c);
        fingerprintOf.put(type, c.getField("LCM_FINGERPRINT").getLong(null));
      } catch (ReflectiveOperationException e) {
        error("type " + type + " of the channel table is not in the jar (" + e + ")");
      }
    }
    Map<String, Seen> seen = new TreeMap<>();
    for (String type : typeOf.values()) seen.put(type, new Seen());

    for (int i = 1; i < args.length; i++) {
      Log log;
      try {
        log = new Log(args[i], "r");
      } catch (IOException e) {
        System.err.println("GrtcLogCheck: " + args[i] + ": cannot open: " + e.getMessage());
        System.exit(2);
        return;
      }
      long events = 0;
      while (true) {
        Log.Event ev;
        try {
          ev = log.readNext();
        } catch (EOFException e) {
          break;
        } catch (IOException e) {
          System.err.println("GrtcLogCheck: " + args[i] + ": not a readable LCM log: " + e.getMessage());
          System.exit(2);
          return;
        }
        events++;
        ev.channel = printable(ev.channel);
        if (ev.channel.startsWith("GRTC_")) check(args[i] + " event " + ev.eventNumber, ev, typeOf, classOf, fingerprintOf, seen);
      }
      System.out.println(args[i] + ": " + events + " events");
    }
    for (Map.Entry<String, Seen> e : seen.entrySet()) {
      Seen s = e.getValue();
      if (s.messages == 0) {
        error("no message of type " + e.getKey() + " in the logs");
        continue;
      }
      System.out.printf("grtc_msgs.%s: %d decoded on %s (%d signed), re-encoded byte for byte; e.g. %s%n", e.getKey(),
                        s.messages, String.join(",", s.channels), s.signed, s.example);
    }
    if (errors > MAX_ERRORS_SHOWN) System.err.println("GrtcLogCheck: ... " + (errors - MAX_ERRORS_SHOWN) + " more");
    if (errors > 0) {
      System.err.println("GrtcLogCheck: " + errors + " check(s) failed");
      System.exit(1);
    }
    System.out.println("GrtcLogCheck: every type decoded");
  }

  static void check(String where, Log.Event ev, Map<String, String> typeOf, Map<String, Class<?>> classOf,
                    Map<String, Long> fingerprintOf, Map<String, Seen> seen) {
    String type = typeOf.get(ev.channel);
    if (type == null) {
      error(where + ": channel " + ev.channel + " is not in the channel table");
      return;
    }
    Class<?> c = classOf.get(type);
    if (c == null) return;  // reported once above
    byte[] data = ev.data;
    if (data.length < 8) {
      error(where + " on " + ev.channel + ": " + data.length + " bytes, shorter than a fingerprint");
      return;
    }
    long fingerprint = 0;
    for (int k = 0; k < 8; k++) fingerprint = (fingerprint << 8) | (data[k] & 0xff);
    if (fingerprint != fingerprintOf.get(type)) {
      error(String.format("%s on %s: fingerprint %016x is not %s's (%016x)", where, ev.channel, fingerprint, type,
                          fingerprintOf.get(type)));
      return;
    }
    Object msg;
    byte[] again;
    try {
      msg = c.getConstructor(byte[].class).newInstance((Object) data);
      ByteArrayOutputStream out = new ByteArrayOutputStream(data.length);
      ((LCMEncodable) msg).encode(new DataOutputStream(out));
      again = out.toByteArray();
    } catch (ReflectiveOperationException | IOException | RuntimeException e) {
      Throwable cause = e.getCause() != null ? e.getCause() : e;
      error(where + " on " + ev.channel + ": " + type + " does not decode (" + data.length + " bytes): " + cause);
      return;
    }
    int rest = data.length - again.length;
    boolean signed = rest == TAG_BYTES && Arrays.equals(Arrays.copyOfRange(data, again.length, again.length + 8), TAG_MAGIC);
    if (rest < 0 || !Arrays.equals(Arrays.copyOf(data, again.length), again)) {
      error(where + " on " + ev.channel + ": " + type + " encodes again differently (" + again.length + " bytes, logged "
            + data.length + ")");
      return;
    }
    if (rest != 0 && !signed) {
      error(where + " on " + ev.channel + ": " + rest + " bytes after the " + type + " that are not a lab-key tag");
      return;
    }
    Seen s = seen.get(type);
    s.messages++;
    if (signed) s.signed++;
    s.channels.add(ev.channel);
    if (s.example.isEmpty()) s.example = "sender " + senderOf(msg);
  }

  // Strings from the wire reach a terminal: control bytes, backslash and non-ASCII as hex escapes.
  static String printable(String s) {
    StringBuilder b = new StringBuilder();
    for (char c : s.toCharArray()) {
      if (c >= 0x20 && c < 0x7f && c != '\\') b.append(c);
      else b.append(c < 0x100 ? String.format("\\x%02x", (int) c) : String.format("\\u%04x", (int) c));
    }
    return b.toString();
  }

  // header.sender_id, for people reading the output.
  static String senderOf(Object msg) {
    try {
      Object header = msg.getClass().getField("header").get(msg);
      return printable(String.valueOf(header.getClass().getField("sender_id").get(header)));
    } catch (ReflectiveOperationException e) {
      return "(no header)";
    }
  }
}
