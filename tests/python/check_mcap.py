#!/usr/bin/env python3
"""Check MCAP logs with the independent reader from the PyPI package ``mcap``.

Usage: check_mcap.py [--expect-topic NAME ...] [--validate-schemas] FILE...

For each FILE this opens a seeking reader with CRC validation
(``mcap.reader.make_reader(f, validate_crcs=True)``) and requires:

- a summary section with a statistics record, whose schema, channel and chunk
  counts match the summary's schemas, channels and chunk indexes, and chunk
  indexes whenever there are messages (the log is chunked and indexed);
- every channel has message encoding ``json`` and a ``jsonschema`` schema whose
  data is a JSON object;
- every message, read through the chunk indexes, has data that ``json.loads``
  decodes to a JSON object, and a log time within the statistics' time range;
- every channel's schema is a valid JSON schema (with the PyPI package
  ``jsonschema``, for the draft the schema's ``$schema`` names), and with
  ``--validate-schemas`` every message validates against it (thorough and slow:
  about a millisecond a message);
- the message count, in total and per channel, equals the statistics;
- a second, linear pass (``NonSeekingReader``, which also checks the data
  section CRC) sees the same number of messages;
- every ``--expect-topic`` topic has a channel with at least one message.

On success it prints one line per file:

    FILE: N messages on M channels, topics: a, b, c

Failures go to stderr as ``check_mcap.py: FILE: FAILED: reason``; all files are
checked, and the exit status is 1 if any failed (2 for usage errors or a
missing ``mcap`` or ``jsonschema`` package).
"""

from __future__ import annotations

import argparse
import json
import sys
from collections import Counter

PROG = "check_mcap.py"

try:
    import jsonschema
    from mcap.reader import NonSeekingReader, SeekingReader, make_reader
except ImportError as exc:  # pragma: no cover - depends on the environment
    print(
        f"{PROG}: the Python packages 'mcap' and 'jsonschema' are required "
        f"(pip install mcap jsonschema): {exc}",
        file=sys.stderr,
    )
    sys.exit(2)


class CheckError(Exception):
    """A file failed a check."""


def _describe(exc: BaseException) -> str:
    detail = str(exc).strip()
    name = type(exc).__name__
    return f"{name}: {detail}" if detail else name


def _check_file(path: str, expect_topics: list[str], validate: bool) -> str:
    with open(path, "rb") as f:
        reader = make_reader(f, validate_crcs=True)
        if not isinstance(reader, SeekingReader):
            raise CheckError("file is not seekable, cannot use the seeking reader")

        try:
            summary = reader.get_summary()
        except Exception as exc:
            raise CheckError(
                "cannot read the footer and summary (truncated, or the log was not "
                f"finished?): {_describe(exc)}"
            ) from exc
        if summary is None:
            raise CheckError("no summary section (was the log finished?)")
        stats = summary.statistics
        if stats is None:
            raise CheckError("the summary has no statistics record")

        if stats.channel_count != len(summary.channels):
            raise CheckError(
                f"statistics say {stats.channel_count} channels, "
                f"the summary lists {len(summary.channels)}"
            )
        if stats.schema_count != len(summary.schemas):
            raise CheckError(
                f"statistics say {stats.schema_count} schemas, "
                f"the summary lists {len(summary.schemas)}"
            )
        if stats.chunk_count != len(summary.chunk_indexes):
            raise CheckError(
                f"statistics say {stats.chunk_count} chunks, "
                f"the summary has {len(summary.chunk_indexes)} chunk indexes"
            )
        if stats.message_count > 0 and not summary.chunk_indexes:
            raise CheckError("messages but no chunk indexes (not chunked and indexed)")

        validators = {}
        for channel_id, channel in sorted(summary.channels.items()):
            where = f"channel {channel_id} (topic {channel.topic!r})"
            if channel.message_encoding != "json":
                raise CheckError(
                    f"{where} has message encoding {channel.message_encoding!r}, not 'json'"
                )
            if channel.schema_id == 0:
                raise CheckError(f"{where} has no schema")
            schema = summary.schemas.get(channel.schema_id)
            if schema is None:
                raise CheckError(f"{where} refers to missing schema {channel.schema_id}")
            if schema.encoding != "jsonschema":
                raise CheckError(
                    f"{where} schema {schema.name!r} has encoding {schema.encoding!r}, "
                    "not 'jsonschema'"
                )
            try:
                schema_json = json.loads(schema.data)
            except ValueError as exc:
                raise CheckError(
                    f"{where} schema {schema.name!r} is not valid JSON: {exc}"
                ) from exc
            if not isinstance(schema_json, dict):
                raise CheckError(f"{where} schema {schema.name!r} is not a JSON object")
            try:
                cls = jsonschema.validators.validator_for(schema_json)
                cls.check_schema(schema_json)
            except jsonschema.exceptions.SchemaError as exc:
                raise CheckError(
                    f"{where} schema {schema.name!r} is not a valid JSON schema: "
                    f"{exc.message}"
                ) from exc
            validators[channel_id] = cls(schema_json)

        counts: Counter[int] = Counter()
        for _schema, channel, message in reader.iter_messages():
            where = (
                f"message {message.sequence} on topic {channel.topic!r} "
                f"(log time {message.log_time})"
            )
            try:
                value = json.loads(message.data)
            except ValueError as exc:
                raise CheckError(f"{where} is not valid JSON: {exc}") from exc
            if not isinstance(value, dict):
                raise CheckError(
                    f"{where} is JSON {type(value).__name__}, not a JSON object"
                )
            error = validate and jsonschema.exceptions.best_match(
                validators[channel.id].iter_errors(value)
            )
            if error:
                path = "/".join(str(p) for p in error.absolute_path) or "(the message)"
                raise CheckError(
                    f"{where} does not match its schema at {path}: {error.message}"
                )
            if not stats.message_start_time <= message.log_time <= stats.message_end_time:
                raise CheckError(
                    f"{where} lies outside the statistics' time range "
                    f"[{stats.message_start_time}, {stats.message_end_time}]"
                )
            counts[channel.id] += 1

        total = sum(counts.values())
        if total != stats.message_count:
            raise CheckError(
                f"read {total} messages through the index, "
                f"statistics say {stats.message_count}"
            )
        for channel_id in sorted(set(counts) | set(stats.channel_message_counts)):
            expected = stats.channel_message_counts.get(channel_id, 0)
            if counts[channel_id] != expected:
                topic = summary.channels[channel_id].topic if channel_id in summary.channels else "?"
                raise CheckError(
                    f"read {counts[channel_id]} messages on channel {channel_id} "
                    f"(topic {topic!r}), statistics say {expected}"
                )

        f.seek(0)
        linear = NonSeekingReader(f, validate_crcs=True)
        linear_total = sum(1 for _ in linear.iter_messages(log_time_order=False))
        if linear_total != total:
            raise CheckError(
                f"a linear read found {linear_total} messages, the indexed read {total}"
            )

    per_topic: Counter[str] = Counter()
    for channel_id, channel in summary.channels.items():
        per_topic[channel.topic] += counts[channel_id]
    for topic in expect_topics:
        if topic not in per_topic:
            raise CheckError(f"expected topic {topic!r} has no channel")
        if per_topic[topic] == 0:
            raise CheckError(f"expected topic {topic!r} has no messages")

    topics = ", ".join(sorted(per_topic)) or "(none)"
    return f"{path}: {total} messages on {len(summary.channels)} channels, topics: {topics}"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog=PROG,
        description="Check MCAP logs with the independent Python mcap reader.",
    )
    parser.add_argument("files", metavar="FILE", nargs="+", help="MCAP file to check")
    parser.add_argument(
        "--expect-topic",
        metavar="NAME",
        action="append",
        default=[],
        help="require a topic with at least one message (repeatable)",
    )
    parser.add_argument(
        "--validate-schemas",
        action="store_true",
        help="validate every message against its channel's JSON schema",
    )
    args = parser.parse_intermixed_args(argv)

    failed = 0
    for path in args.files:
        try:
            print(_check_file(path, args.expect_topic, args.validate_schemas), flush=True)
        except CheckError as exc:
            failed += 1
            print(f"{PROG}: {path}: FAILED: {exc}", file=sys.stderr, flush=True)
        except Exception as exc:  # the reader's own errors: bad CRC, truncation, ...
            failed += 1
            print(
                f"{PROG}: {path}: FAILED: {_describe(exc)}",
                file=sys.stderr,
                flush=True,
            )
    if failed:
        print(f"{PROG}: {failed} of {len(args.files)} files failed", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
