#pragma once
/// @file
/// PX4 ULog files, the autopilot's flight log, read a message at a time in constant memory.
///
/// Layout (little-endian): a 16-byte header (the magic `ULog` 0x01 0x12 0x35, a version byte,
/// the uint64 start time in microseconds); then messages, each a 3-byte header (uint16 payload
/// size, a type character) and its payload. The definitions section holds the flag bits ('B',
/// first), message formats ('F': `name:type field;type[n] field;...`, nested by format name),
/// information ('I', 'M' multi), parameters ('P') and parameter defaults ('Q'). The data
/// section starts at the first subscription ('A': a format by name, a multi-instance id and
/// the message id of its data) or logged string; it holds data ('D'), logged strings ('L',
/// 'C' tagged), sync markers ('S'), dropouts ('O'), unsubscriptions ('R') and more 'I', 'M'
/// and 'P'. Appended data (incompatible flag bit 0, at the flag bits' offsets) is read as
/// more of the data section. Timestamps are on the autopilot's clock: microseconds since boot.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace evalt {

/// A primitive field type of a ULog format.
enum class UlogType : std::uint8_t {
  int8,
  uint8,
  int16,
  uint16,
  int32,
  uint32,
  int64,
  uint64,
  float32,
  float64,
  boolean,
  character
};

/// One primitive field of a compiled format: nested formats are flattened with `.` and arrays
/// get an index (`q[0]`, `accel.x`, `esc[2].rpm`). Padding fields (`_padding...`) are left out.
/// A `char[n]` field stays one field of `count` n.
struct UlogField {
  std::string name;
  UlogType type = UlogType::uint8;
  std::uint32_t offset = 0;  ///< bytes from the start of the message
  std::uint32_t count = 1;   ///< characters of a `char[n]`; 1 otherwise
};

/// A message format compiled for reading its data.
struct UlogFormat {
  std::string name;
  std::uint32_t size = 0;         ///< bytes, padding included
  std::uint32_t logged_size = 0;  ///< bytes a data message holds: trailing padding is not logged
  std::vector<UlogField> fields;
  /// The field named `name`; nullptr when none.
  const UlogField* find(std::string_view field_name) const noexcept;
};

/// An information, parameter or default-parameter value.
struct UlogValue {
  std::string name;              ///< the key's field name: `sys_name`, `FW_AIRSPD_TRIM`
  std::string type;              ///< the key's type: `char[3]`, `int32_t`, `float`...
  std::string text;              ///< a `char[n]` value as text; a number as the shortest text that reads back
  std::optional<double> number;  ///< a numeric value (a scalar of a primitive type)
};

/// A subscription: the data messages of one topic instance.
struct UlogSubscription {
  std::uint16_t msg_id = 0;
  std::uint8_t multi_id = 0;  ///< the instance: 0 for the first sensor of a kind, 1 for the second...
  std::string topic;          ///< the format's name
  const UlogFormat* format = nullptr;
};

/// One message of the data section, valid until the next call of `UlogReader::next`.
struct UlogMessage {
  enum class Kind {
    data,               ///< `subscription`, `payload`, `timestamp_us`
    logged_string,      ///< `log_level`, `timestamp_us`, `text` ('L'; 'C' adds `tag`)
    subscription,       ///< `subscription` (a new one)
    unsubscription,     ///< `subscription`
    info,               ///< `value` ('I'; 'M' sets `is_continued` too)
    parameter,          ///< `value` (a parameter changed in flight)
    default_parameter,  ///< `value`, `default_types`
    sync,
    dropout,  ///< `dropout_ms`
    unknown,  ///< a message type this reader does not know (the format says: ignore it)
  };
  Kind kind = Kind::unknown;
  char type = 0;            ///< the message's type character
  std::int64_t offset = 0;  ///< byte offset of its header in the file
  const UlogSubscription* subscription = nullptr;
  std::span<const std::uint8_t> payload;  ///< data: the topic's bytes (`logged_size` of them)
  std::int64_t timestamp_us = 0;
  std::uint8_t log_level = 0;
  std::uint16_t tag = 0;
  std::string_view text;
  const UlogValue* value = nullptr;
  bool multi = false, is_continued = false;
  std::uint8_t default_types = 0;
  std::uint16_t dropout_ms = 0;
};

/// How many parameter keys `UlogReader` keeps: PX4 logs a thousand or two, and beyond this a
/// hostile log only costs memory and time (the rest are counted).
inline constexpr std::size_t max_ulog_parameters = 16384;
/// How far a data message's time may run ahead of the latest of the log so far: no logger is
/// silent for a day, while a damaged timestamp is years out (us).
inline constexpr std::int64_t max_ulog_time_jump_us = std::int64_t{24} * 3600 * 1'000'000;

/// The numeric field `field` of a data message's `payload`, as a double (bool: 0 or 1; char:
/// its code). `index` picks an element of a `char[n]` field.
double ulog_number(std::span<const std::uint8_t> payload, const UlogField& field, std::uint32_t index = 0);

/// Reads a ULog file in constant memory: the definitions when opened, then the data section a
/// message at a time.
///
/// A log cut off mid-message (power lost in flight) reads to its last whole message:
/// `truncation()` then says where it ends. Damage is an `InputError` naming the byte offset:
/// a bad magic, incompatible flags this reader does not know, a format that does not parse,
/// nests in a circle or deeper than 32 levels, names a type not defined or is larger than a
/// message (every format, used or not, is checked once the data section starts; a log that
/// ends inside its definitions may lack formats its formats nest, as a cut leaves them), a
/// subscription of an undefined format, data for a message id never subscribed, data shorter
/// or longer than its format, a bad sync marker; and formats that expand beyond what any log
/// holds (262,144 fields). A device (/dev/zero) is refused before it is read. Unknown message
/// types are skipped and counted, as the format requires of readers, and so are data messages
/// whose time runs back within their subscription (narrower timestamps than 64 bits are
/// unwrapped first) and those whose time jumps over a day (86,400 s) beyond the latest time of
/// the log so far (the header's start time to begin with): no logger is silent for a day, a
/// damaged timestamp is years out. Information values keep the first of each key (at most
/// 4,096 keys); multi-information up to 16 MiB; parameters the last value of each key in the
/// place of its first (at most 16,384 keys, the rest counted).
class UlogReader final {
public:
  /// Opens `path` and reads the header and the definitions section. Throws `InputError`.
  explicit UlogReader(const std::filesystem::path& path);
  ~UlogReader();
  UlogReader(UlogReader&&) noexcept;
  UlogReader& operator=(UlogReader&&) noexcept;

  std::uint8_t version() const noexcept;
  std::int64_t start_time_us() const noexcept;  ///< the header's timestamp
  std::int64_t file_size() const noexcept;
  bool has_appended_data() const noexcept;

  /// The formats by name, compiled once they are subscribed (or nested in a subscribed one).
  const std::map<std::string, UlogFormat, std::less<>>& formats() const noexcept;
  /// Information values ('I') read so far, in file order.
  const std::vector<UlogValue>& info() const noexcept;
  /// Multi-information values ('M') read so far, in file order; a value continued over several
  /// messages is joined into one.
  const std::vector<UlogValue>& multi_info() const noexcept;
  /// The parameters as the definitions section sets them (changes in flight come as messages),
  /// in the order their keys first come, each with its last value there: a key given twice
  /// starts the log with its second value, as PX4 would take it (pyulog reads it so too).
  const std::vector<UlogValue>& parameters() const noexcept;
  /// Parameter messages of the definitions section not kept: their keys came after the first
  /// 16,384 (no real log has so many; a hostile one would cost memory and time).
  std::int64_t parameters_left_out() const noexcept;
  /// The information value ('I') named `name` (definitions or data seen so far); nullptr when none.
  const UlogValue* find_info(std::string_view name) const noexcept;
  /// The initial parameter named `name`; nullptr when none.
  const UlogValue* find_parameter(std::string_view name) const noexcept;
  /// Every subscription so far, by message id.
  const std::map<std::uint16_t, UlogSubscription>& subscriptions() const noexcept;

  /// Replaces `message` with the next message of the data section; false at the end.
  bool next(UlogMessage& message);

  /// Once `next` has returned false: empty when the log ended on a whole message, else where
  /// and how it was cut ("byte 1190063: the log ends 12 bytes into a 60-byte 'D' message").
  const std::string& truncation() const noexcept;
  /// Unknown message types skipped so far.
  std::int64_t unknown_messages() const noexcept;
  /// Data messages skipped so far because their time ran back within their subscription.
  std::int64_t out_of_order_messages() const noexcept;
  /// Data messages skipped so far because their time jumped more than a day beyond the log's
  /// latest time (a damaged timestamp).
  std::int64_t time_jump_messages() const noexcept;

  struct State;

private:
  std::unique_ptr<State> state_;
};

}  // namespace evalt
