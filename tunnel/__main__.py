from tunnel.cli import app

app(prog_name="tunnel")
