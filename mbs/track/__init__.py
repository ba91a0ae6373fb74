"""Track models: the fastening (rail seat) force elements, their recipe and component figures."""
