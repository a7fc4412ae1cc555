"""One set of storage tests, run against the file store and the S3 store (media_fixtures.py)."""

from __future__ import annotations

import random
import threading

import pytest

from moladis.app.media.store import MissingObject, check_key

from .media_fixtures import media_store, s3_server  # noqa: F401 (fixtures)

DATA = random.Random(21).randbytes(300_000)


def test_put_then_read_whole_and_ranges(media_store):  # noqa: F811
    media_store.put("throws/a/clip.webm", DATA, content_type="video/webm")
    assert media_store.size("throws/a/clip.webm") == len(DATA)
    assert media_store.read("throws/a/clip.webm") == DATA
    assert media_store.read("throws/a/clip.webm", 0, 0) == DATA[:1]
    assert media_store.read("throws/a/clip.webm", 1000, 1999) == DATA[1000:2000]
    assert media_store.read("throws/a/clip.webm", 299_990) == DATA[299_990:]


def test_missing_object_reads_as_missing(media_store):  # noqa: F811
    assert media_store.size("throws/none/clip.webm") is None
    with pytest.raises(MissingObject, match="no media object 'throws/none/clip.webm'"):
        media_store.read("throws/none/clip.webm")


def test_delete_removes_and_repeats_quietly(media_store):  # noqa: F811
    media_store.put("throws/b/clip.mp4", DATA[:1000], content_type="video/mp4")
    media_store.put("throws/c/clip.mp4", DATA[:10], content_type="video/mp4")
    media_store.delete("throws/b/clip.mp4")
    assert media_store.size("throws/b/clip.mp4") is None
    media_store.delete("throws/b/clip.mp4")  # a retried delete is not an error
    assert media_store.read("throws/c/clip.mp4") == DATA[:10]  # the other object stays


def test_put_overwrites_whole(media_store):  # noqa: F811
    media_store.put("throws/d/clip.webm", DATA, content_type="video/webm")
    media_store.put("throws/d/clip.webm", b"short", content_type="video/webm")
    assert media_store.read("throws/d/clip.webm") == b"short"
    assert media_store.size("throws/d/clip.webm") == 5


def test_concurrent_readers_never_see_a_partial_object(media_store):  # noqa: F811
    key = "throws/e/clip.webm"
    media_store.put(key, DATA, content_type="video/webm")
    other = bytes(reversed(DATA))
    seen: list[int] = []

    def read() -> None:
        for _ in range(5):
            got = media_store.read(key)
            seen.append(0 if got == DATA else 1 if got == other else -1)

    readers = [threading.Thread(target=read) for _ in range(3)]
    for t in readers:
        t.start()
    media_store.put(key, other, content_type="video/webm")
    for t in readers:
        t.join()
    assert -1 not in seen, f"a reader saw an object that was neither version: {seen}"


@pytest.mark.parametrize("key", ["../etc/passwd", "/abs", "a//b", "a/../b", "", "a/b c"])
def test_keys_outside_the_store_are_refused(key):
    with pytest.raises(ValueError, match="media key must be a relative path"):
        check_key(key)
