from tunnel.cli.main import app

app(prog_name="tunnel")
