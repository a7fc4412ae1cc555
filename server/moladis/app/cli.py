"""`moladis serve`, `moladis users create`, `moladis demo seed` (registered by moladis/cli.py)."""

from __future__ import annotations

import argparse
import sys


def register(subparsers: argparse._SubParsersAction) -> None:
    serve = subparsers.add_parser("serve", help="run migrations, then serve the API and the web app")
    serve.add_argument("--host", default="127.0.0.1")
    serve.add_argument("--port", type=int, default=None, help="default 8000, or 8443 with --tls")
    serve.add_argument("--workers", type=int, default=None, help="uvicorn workers (default MOLADIS_WORKERS or 1)")
    serve.add_argument("--tls", action="store_true",
                       help="HTTPS with this install's own CA under <data dir>/tls (created on first use), for a "
                            "phone at the field; prints the phone URL, a QR code and the Android steps")
    serve.add_argument("--log-level", default="warning", choices=["critical", "error", "warning", "info", "debug"],
                       help="uvicorn's log level; 'info' adds one access line per request (client address "
                            "as the server resolved it)")
    serve.set_defaults(func=cmd_serve)

    users = subparsers.add_parser("users", help="manage logins")
    users_sub = users.add_subparsers(dest="users_command", required=True)
    create = users_sub.add_parser("create", help="create a login")
    create.add_argument("--email", required=True)
    create.add_argument("--password", required=True)
    create.add_argument("--role", required=True, choices=["coach", "athlete", "admin"])
    create.add_argument("--name", default="", help="full name")
    create.set_defaults(func=cmd_users_create)

    demo = subparsers.add_parser("demo", help="demo data")
    demo_sub = demo.add_subparsers(dest="demo_command", required=True)
    seed = demo_sub.add_parser("seed", help="a demo coach and squad with three months of simulated throws")
    seed.add_argument("--force-demo", action="store_true",
                      help="seed also a database other than the default local SQLite (it creates a known login)")
    seed.set_defaults(func=cmd_demo_seed)
    remove = demo_sub.add_parser("remove", help="delete the demo data (rows marked is_demo) and the demo logins")
    remove.set_defaults(func=cmd_demo_remove)

    from moladis.app.crud.summaries import register as register_summaries

    register_summaries(subparsers)  # `moladis summaries rebuild`


def _settings():  # noqa: ANN202
    from moladis.app.core.config import SettingsError, get_settings

    try:
        return get_settings()
    except SettingsError as exc:
        print(f"moladis: {exc}", file=sys.stderr)
        raise SystemExit(2) from None


def cmd_serve(args: argparse.Namespace) -> int:
    import uvicorn

    from moladis.app.core.db import run_migrations

    settings = _settings()
    run_migrations(settings.database_url)  # once, before any worker starts
    demo_line = _secure_demo(settings, args.host)
    workers = args.workers or settings.workers
    port = args.port or (8443 if args.tls else 8000)
    web = settings.web_dist / "index.html"
    app, tls_options = "moladis.app.main:create_app", {}
    if args.tls:
        from moladis.app import tls

        files = tls.ensure_certificates(settings.data_dir)
        app = "moladis.app.tls:create_tls_app"
        tls_options = {"ssl_certfile": str(files.cert), "ssl_keyfile": str(files.key)}
        print(tls.field_instructions(files, args.host, port), flush=True)
    scheme = "https" if args.tls else "http"
    # X-Forwarded-For is believed only from the proxies named in MOLADIS_TRUSTED_PROXIES (none by
    # default): the login limiter counts request.client.host, which must be the real client.
    trusted = settings.trusted_proxies
    proxies = f", trusting X-Forwarded-For from {','.join(trusted)}" if trusted else ""
    print(f"MOLADIS on {scheme}://{args.host}:{port} ({workers} worker(s), "
          f"{'sqlite' if settings.is_sqlite else 'postgresql'}, web: {web if web.is_file() else 'build missing'}"
          f"{proxies})", flush=True)
    if demo_line:
        print(demo_line, flush=True)
    uvicorn.run(app, factory=True, host=args.host, port=port, workers=workers, log_level=args.log_level,
                proxy_headers=bool(trusted), forwarded_allow_ips=",".join(trusted) if trusted else None,
                **tls_options)
    return 0


def _secure_demo(settings, host: str) -> str | None:  # noqa: ANN001
    """Beyond loopback the published demo password stops working (issue 24, row 4)."""
    from moladis.app.core.db import make_engine, make_sessionmaker
    from moladis.app.demo import DEMO_ATHLETE_EMAIL, DEMO_EMAIL
    from moladis.app.demo_access import secure_demo_logins

    engine = make_engine(settings.database_url)
    try:
        with make_sessionmaker(engine)() as db:
            password = secure_demo_logins(db, data_dir=settings.data_dir, host=host)
    finally:
        engine.dispose()
    if password is None:
        return None
    return (f"listening beyond loopback ({host}): the README's demo password does not work here; this install's "
            f"demo logins are {DEMO_EMAIL} and {DEMO_ATHLETE_EMAIL} with password {password} "
            f"(kept in {settings.data_dir / 'demo_password'})")


def cmd_users_create(args: argparse.Namespace) -> int:
    from moladis.app.core.db import make_engine, make_sessionmaker, run_migrations
    from moladis.app.crud.errors import ConflictError
    from moladis.app.crud.users import create_user

    settings = _settings()
    run_migrations(settings.database_url)
    if len(args.password) < 8:
        print("moladis: password must be at least 8 characters", file=sys.stderr)
        return 2
    engine = make_engine(settings.database_url)
    try:
        with make_sessionmaker(engine)() as db:
            try:
                user = create_user(db, email=args.email, password=args.password, role=args.role, full_name=args.name)
                db.commit()
            except ConflictError as exc:
                print(f"moladis: {exc.detail}: {args.email}", file=sys.stderr)
                return 1
            print(f"created {user.role} {user.email} (id {user.id})")
    finally:
        engine.dispose()
    return 0


def is_default_database(settings) -> bool:  # noqa: ANN001
    """The local SQLite that `make run` uses when MOLADIS_DATABASE_URL is not set."""
    return settings.database_url == f"sqlite:///{(settings.data_dir / 'moladis.db').as_posix()}"


def cmd_demo_seed(args: argparse.Namespace) -> int:
    import os
    import time

    started = time.perf_counter()  # the imports below (numpy, the pipeline) count too
    from moladis.app.core.db import make_engine, make_sessionmaker, run_migrations
    from moladis.app.demo import DEMO_ATHLETE_EMAIL, DEMO_EMAIL, DEMO_PASSWORD, seed_demo

    settings = _settings()
    if not is_default_database(settings) and not args.force_demo:
        # The demo creates logins whose password is in the README: never by accident on a
        # database people use (issue 12, row 7).
        print("moladis: refusing to seed demo data (with a published demo login) into a configured "
              "database (MOLADIS_DATABASE_URL); pass --force-demo if that is really wanted, and "
              "`moladis demo remove` takes it out again", file=sys.stderr)
        return 2
    run_migrations(settings.database_url)
    engine = make_engine(settings.database_url)
    try:
        with make_sessionmaker(engine)() as db:
            report = seed_demo(db)
    finally:
        engine.dispose()
    cpu = os.times()  # the pool's worker processes count as children once joined
    cpu_s = cpu.user + cpu.system + cpu.children_user + cpu.children_system
    print(f"{report} in {time.perf_counter() - started:.1f} s (CPU {cpu_s:.1f} s)")
    print(f"demo logins: coach   {DEMO_EMAIL} / {DEMO_PASSWORD}")
    print(f"             athlete {DEMO_ATHLETE_EMAIL} / {DEMO_PASSWORD}")
    print("             (on loopback only: `moladis serve` on any other address gives them this install's "
          "own password and prints it)")
    return 0


def cmd_demo_remove(args: argparse.Namespace) -> int:
    from moladis.app.core.db import make_engine, make_sessionmaker, run_migrations
    from moladis.app.demo import remove_demo

    settings = _settings()
    run_migrations(settings.database_url)
    engine = make_engine(settings.database_url)
    try:
        with make_sessionmaker(engine)() as db:
            print(remove_demo(db))
    finally:
        engine.dispose()
    return 0
