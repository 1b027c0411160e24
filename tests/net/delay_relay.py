#!/usr/bin/env python3
"""A TCP relay that holds every byte for a fixed one-way delay in each direction.

The shaped-link tests (tests/net/shaped-link.sh) take rate and loss from the
kernel (tc tbf and an nftables drop rule on a veth pair between two network
namespaces); this kernel has no sch_netem, so the round trip's propagation
delay is added here, in the client's namespace, between the client and the
shaped link. Bytes are forwarded in the chunks they arrive in, each released
`delay` seconds after it arrived; at most MAX_BUFFERED bytes wait per
direction (reading pauses beyond that), so a fast sender cannot grow it
without bound.

usage: delay_relay.py LISTEN_HOST LISTEN_PORT TARGET_HOST TARGET_PORT ONE_WAY_MS
"""
import asyncio
import sys
import time

MAX_BUFFERED = 8 << 20
CHUNK = 64 << 10


async def pump(reader, writer, delay):
    queue = asyncio.Queue()
    buffered = 0
    space = asyncio.Event()
    space.set()

    async def release():
        nonlocal buffered
        while True:
            due, data = await queue.get()
            if data is None:
                break
            wait = due - time.monotonic()
            if wait > 0:
                await asyncio.sleep(wait)
            writer.write(data)
            await writer.drain()
            buffered -= len(data)
            if buffered <= MAX_BUFFERED:
                space.set()
        writer.close()

    releaser = asyncio.create_task(release())
    try:
        while True:
            await space.wait()
            data = await reader.read(CHUNK)
            if not data:
                break
            buffered += len(data)
            if buffered > MAX_BUFFERED:
                space.clear()
            queue.put_nowait((time.monotonic() + delay, data))
    except (ConnectionError, OSError):
        pass
    queue.put_nowait((0.0, None))
    try:
        await releaser
    except (ConnectionError, OSError):
        pass


async def main():
    listen_host, listen_port, target_host, target_port, one_way_ms = sys.argv[1:6]
    delay = float(one_way_ms) / 1000.0

    async def serve(client_reader, client_writer):
        try:
            server_reader, server_writer = await asyncio.open_connection(
                target_host, int(target_port))
        except OSError:
            client_writer.close()
            return
        await asyncio.gather(pump(client_reader, server_writer, delay),
                             pump(server_reader, client_writer, delay))

    server = await asyncio.start_server(serve, listen_host, int(listen_port))
    print("relay ready", flush=True)
    async with server:
        await server.serve_forever()


if __name__ == "__main__":
    asyncio.run(main())
