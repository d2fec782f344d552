"""Our generated interfaces against rosbags' independent CDR implementation and RIHS01 type hashing.

Note: rclpy 7.1.6's ``serialize_message`` returns a buffer sized by Fast-CDR's upper-bound estimate and
leaves alignment padding uninitialised, so its raw bytes are not a canonical CDR encoding (the bytes on
the wire are: see test_transport.py). Here we check that both implementations read each other's output.
"""
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from sample_messages import fill, to_rosbags

from bench_bag.typestore import typestore

from bench_wire import messages as msg_defs

MESSAGES = msg_defs.message_names()


def test_every_message_file_is_generated():
    assert len(MESSAGES) >= 15
    for name in MESSAGES:
        msg_defs.rclpy_class(name)


@pytest.mark.parametrize("name", MESSAGES)
@pytest.mark.parametrize("length", [0, 1, 4])
def test_rosbags_bytes_read_back_identically_by_rclpy(name, length):
    store = typestore()
    cls = msg_defs.rclpy_class(name)
    msg = fill(cls, seed=7, n=length)
    theirs = bytes(store.serialize_cdr(to_rosbags(msg, store), name))
    back = deserialize_message(theirs, cls)
    assert back == msg
    # and rclpy's own encoding decodes to the same content
    assert deserialize_message(serialize_message(msg), cls) == msg


@pytest.mark.parametrize("name", MESSAGES)
def test_type_hash_equals_rosbags_rihs01(name):
    store = typestore()
    assert msg_defs.generated_type_hash(name) == store.hash_rihs01(name)
    assert msg_defs.generated_type_hash(name).startswith("RIHS01_")
