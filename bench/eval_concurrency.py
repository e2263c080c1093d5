#!/usr/bin/env python3
"""`vilain eval` against a local Chat Completions server that answers after a fixed delay:
wall time beside the ideal (calls x delay / concurrency) at several concurrency limits.

    cargo build --release -p vilain-cli
    python3 bench/eval_concurrency.py [--delay 0.3] [--concurrency 1,8,32] [--repeat 4]

The server (127.0.0.1, an ephemeral port, stopped at the end) answers every request with the
ground truth of the problem whose instruction comes last in the prompt, so each generation is
one call (ViLaIn-whole, no CR needed); the count of calls is the server's own.
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DOMAIN = ROOT / "data/prodg/cooking"


def truths() -> list[tuple[str, str]]:
    return [
        (
            (DOMAIN / f"instructions/problem{i}.txt").read_text().strip(),
            (DOMAIN / f"problems/problem{i}.pddl").read_text(),
        )
        for i in range(1, 11)
    ]


def serve(delay: float) -> tuple[ThreadingHTTPServer, list[int]]:
    known = truths()
    calls = [0]
    lock = threading.Lock()

    class Handler(BaseHTTPRequestHandler):
        def log_message(self, *args: object) -> None:
            pass

        def do_POST(self) -> None:
            body = json.loads(self.rfile.read(int(self.headers["Content-Length"])))
            text = "\n".join(m.get("content", "") for m in body["messages"])
            best = max(range(len(known)), key=lambda i: text.rfind(known[i][0]))
            with lock:
                calls[0] += 1
            time.sleep(delay)
            answer = {
                "choices": [
                    {"message": {"role": "assistant", "content": known[best][1]}, "finish_reason": "stop"}
                ],
                "usage": {"prompt_tokens": len(text) // 4, "completion_tokens": 100},
            }
            data = json.dumps(answer).encode()
            self.send_response(200)
            self.send_header("Content-Type", "application/json")
            self.send_header("Content-Length", str(len(data)))
            self.end_headers()
            self.wfile.write(data)

    class Server(ThreadingHTTPServer):
        # The default listen backlog (5) drops connections beyond it at high concurrency; the
        # client then waits for a SYN retransmit (1 s): that would time the server, not vilain.
        request_queue_size = 256

    server = Server(("127.0.0.1", 0), Handler)
    server.daemon_threads = True
    threading.Thread(target=server.serve_forever, daemon=True).start()
    return server, calls


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--vilain", type=Path, default=ROOT / "target/release/vilain")
    ap.add_argument("--delay", type=float, default=0.3)
    ap.add_argument("--concurrency", default="1,8,32")
    ap.add_argument("--repeat", type=int, default=4, help="generations per problem (10 problems)")
    args = ap.parse_args()
    server, calls = serve(args.delay)
    url = f"http://127.0.0.1:{server.server_address[1]}/v1"
    print(f"{'concurrency':>11} {'calls':>6} {'wall s':>8} {'ideal s':>8} {'ratio':>6}")
    for c in [int(x) for x in args.concurrency.split(",")]:
        out = Path(tempfile.mkdtemp(prefix="vilain-eval-bench-"))
        before = calls[0]
        t0 = time.perf_counter()
        subprocess.run(
            [
                str(args.vilain),
                "eval",
                "--data",
                str(ROOT / "data/prodg"),
                "--domain",
                "cooking",
                "--whole",
                "--repeat",
                str(args.repeat),
                "--cr",
                "0",
                "--concurrency",
                str(c),
                "--llm-url",
                url,
                "--model",
                "bench",
                "--knowledge",
                str(ROOT / "knowledge/cooking.toml"),
                "--out",
                str(out),
            ],
            check=True,
            capture_output=True,
            cwd=ROOT,
        )
        wall = time.perf_counter() - t0
        n = calls[0] - before
        ideal = n * args.delay / c
        print(f"{c:>11} {n:>6} {wall:>8.2f} {ideal:>8.2f} {wall / ideal:>6.2f}")
        shutil.rmtree(out)
    server.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
