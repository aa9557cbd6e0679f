from tunnel.cli.main import main

main()
