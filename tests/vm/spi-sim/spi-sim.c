// SPDX-License-Identifier: GPL-2.0
/*
 * spi-sim - an SPI controller whose transfers are answered by a program in
 * user space, as gpio-sim does for GPIO lines. Built out of tree by
 * tests/vm/setup against the VM's Debian kernel headers (6.1); loaded only
 * inside the tests/vm guest.
 *
 * One controller (dynamic bus number; bus 0 in the guest, which has no
 * other SPI controller) with `ncs` chip selects (module parameter, default
 * 2), and one spi_device per chip select with modalias "spi-sim-dev" and no
 * driver: the test binds spidev to them through driver_override, as a user
 * of a board without a device tree does, so that the spidev ioctls
 * (SPI_IOC_MESSAGE, the mode and speed ioctls) run the kernel's real
 * spidev and SPI core code.
 *
 * The user-space side opens /dev/spi-sim (one opener at a time) and reads
 * one request per spi_transfer: struct spisim_req followed by len bytes of
 * transmit data (zeros where the transfer has no tx buffer). It answers
 * with struct spisim_rsp followed by len bytes of receive data. The
 * controller waits for the answer (killable, 2 s at most: then the
 * transfer fails with -ETIMEDOUT). With nobody on /dev/spi-sim, every
 * transfer reads 0xFF, like MISO pulled up with no chip on the bus.
 * poll() on /dev/spi-sim reports POLLIN while a request waits to be read.
 *
 * Chip select: flag SPISIM_CS_BEGIN on the first transfer after chip
 * select became active, SPISIM_CS_END on the last before it goes inactive
 * (the end of the message, or a transfer with cs_change set in the middle
 * of one). The controller itself has no clock: a transfer takes as long as
 * the user-space side takes to answer.
 */
#include <linux/fs.h>
#include <linux/miscdevice.h>
#include <linux/module.h>
#include <linux/mutex.h>
#include <linux/platform_device.h>
#include <linux/poll.h>
#include <linux/sched/signal.h>
#include <linux/slab.h>
#include <linux/spi/spi.h>
#include <linux/uaccess.h>
#include <linux/wait.h>

#define SPISIM_MAGIC 0x53495053u /* "SPIS" little-endian */
#define SPISIM_MAX_LEN 4096u
#define SPISIM_TIMEOUT (2 * HZ)

#define SPISIM_CS_BEGIN 0x1u
#define SPISIM_CS_END 0x2u
#define SPISIM_NO_TX 0x4u
#define SPISIM_NO_RX 0x8u

struct spisim_req {
	__le32 magic;
	__le32 seq;
	__le16 cs;
	__le16 flags;
	__le32 len;
	__le32 speed_hz;
	__le16 mode;
	__u8 bits_per_word;
	__u8 pad;
} __packed;

struct spisim_rsp {
	__le32 seq;
	__le32 len;
} __packed;

static unsigned int ncs = 2;
module_param(ncs, uint, 0444);
MODULE_PARM_DESC(ncs, "number of chip selects (and spi devices), 1..8");

enum spisim_state { ST_IDLE, ST_PENDING, ST_TAKEN, ST_DONE };

struct spisim {
	struct spi_controller *ctlr;
	struct miscdevice misc;
	struct mutex lock;        /* state, buffers, opened */
	wait_queue_head_t req_wq; /* user space waits for a request */
	wait_queue_head_t rsp_wq; /* the controller waits for the answer */
	bool opened;
	enum spisim_state state;
	u32 seq;
	struct spisim_req req;
	u8 *tx;
	u8 *rx;
	u32 len;
};

static struct platform_device *spisim_pdev;
static struct spisim *spisim;

/* Hand one transfer to user space and wait for its answer. */
static int spisim_xfer(struct spisim *s, struct spi_device *spi, struct spi_transfer *t, u16 flags)
{
	long left;
	int ret = 0;

	if (t->len > SPISIM_MAX_LEN)
		return -EMSGSIZE;
	mutex_lock(&s->lock);
	if (!s->opened) {
		mutex_unlock(&s->lock);
		if (t->rx_buf)
			memset(t->rx_buf, 0xFF, t->len); /* nobody there: MISO floats high */
		return 0;
	}
	s->seq++;
	s->len = t->len;
	if (t->tx_buf)
		memcpy(s->tx, t->tx_buf, t->len);
	else
		memset(s->tx, 0, t->len);
	s->req.magic = cpu_to_le32(SPISIM_MAGIC);
	s->req.seq = cpu_to_le32(s->seq);
	s->req.cs = cpu_to_le16(spi->chip_select);
	s->req.flags = cpu_to_le16(flags | (t->tx_buf ? 0 : SPISIM_NO_TX) | (t->rx_buf ? 0 : SPISIM_NO_RX));
	s->req.len = cpu_to_le32(t->len);
	s->req.speed_hz = cpu_to_le32(t->speed_hz);
	s->req.mode = cpu_to_le16((u16)spi->mode);
	s->req.bits_per_word = t->bits_per_word;
	s->req.pad = 0;
	s->state = ST_PENDING;
	mutex_unlock(&s->lock);
	wake_up_interruptible(&s->req_wq);

	/* Killable, not interruptible: a stopped caller (SIGSTOP) keeps its
	 * transfer; only a fatal signal or the timeout abandons it. */
	left = wait_event_killable_timeout(s->rsp_wq, READ_ONCE(s->state) == ST_DONE ||
					   READ_ONCE(s->state) == ST_IDLE, SPISIM_TIMEOUT);
	mutex_lock(&s->lock);
	if (s->state == ST_DONE) {
		if (t->rx_buf)
			memcpy(t->rx_buf, s->rx, t->len);
	} else if (s->state == ST_IDLE) {
		/* the user-space side closed the device: no chip */
		if (t->rx_buf)
			memset(t->rx_buf, 0xFF, t->len);
	} else {
		ret = left < 0 ? (int)left : -ETIMEDOUT;
	}
	s->state = ST_IDLE;
	mutex_unlock(&s->lock);
	return ret;
}

static int spisim_transfer_one_message(struct spi_controller *ctlr, struct spi_message *msg)
{
	struct spisim *s = spi_controller_get_devdata(ctlr);
	struct spi_transfer *t;
	bool cs_active = false;
	int ret = 0;

	list_for_each_entry(t, &msg->transfers, transfer_list) {
		const bool last = list_is_last(&t->transfer_list, &msg->transfers);
		u16 flags = 0;

		if (!cs_active) {
			flags |= SPISIM_CS_BEGIN;
			cs_active = true;
		}
		/* cs_change: on the last transfer it leaves CS active, elsewhere it
		 * toggles CS after this transfer */
		if ((last && !t->cs_change) || (!last && t->cs_change)) {
			flags |= SPISIM_CS_END;
			cs_active = false;
		}
		ret = spisim_xfer(s, msg->spi, t, flags);
		if (ret < 0)
			break;
		msg->actual_length += t->len;
		spi_transfer_delay_exec(t);
	}
	msg->status = ret;
	spi_finalize_current_message(ctlr);
	return ret;
}

static size_t spisim_max_size(struct spi_device *spi)
{
	return SPISIM_MAX_LEN;
}

/* ---- /dev/spi-sim ---- */

static int spisim_open(struct inode *inode, struct file *f)
{
	struct spisim *s = spisim;

	mutex_lock(&s->lock);
	if (s->opened) {
		mutex_unlock(&s->lock);
		return -EBUSY;
	}
	s->opened = true;
	mutex_unlock(&s->lock);
	f->private_data = s;
	return nonseekable_open(inode, f);
}

static int spisim_release(struct inode *inode, struct file *f)
{
	struct spisim *s = f->private_data;

	mutex_lock(&s->lock);
	s->opened = false;
	if (s->state == ST_PENDING || s->state == ST_TAKEN)
		s->state = ST_IDLE; /* the waiting transfer reads 0xFF */
	mutex_unlock(&s->lock);
	wake_up(&s->rsp_wq);
	return 0;
}

static ssize_t spisim_read(struct file *f, char __user *buf, size_t count, loff_t *ppos)
{
	struct spisim *s = f->private_data;
	size_t n;
	int ret;

	for (;;) {
		mutex_lock(&s->lock);
		if (s->state == ST_PENDING)
			break;
		mutex_unlock(&s->lock);
		if (f->f_flags & O_NONBLOCK)
			return -EAGAIN;
		ret = wait_event_interruptible(s->req_wq, READ_ONCE(s->state) == ST_PENDING);
		if (ret)
			return ret;
	}
	n = sizeof(s->req) + s->len;
	if (count < n) {
		mutex_unlock(&s->lock);
		return -EMSGSIZE;
	}
	if (copy_to_user(buf, &s->req, sizeof(s->req)) ||
	    copy_to_user(buf + sizeof(s->req), s->tx, s->len)) {
		mutex_unlock(&s->lock);
		return -EFAULT;
	}
	s->state = ST_TAKEN;
	mutex_unlock(&s->lock);
	return n;
}

static ssize_t spisim_write(struct file *f, const char __user *buf, size_t count, loff_t *ppos)
{
	struct spisim *s = f->private_data;
	struct spisim_rsp rsp;

	if (count < sizeof(rsp))
		return -EINVAL;
	if (copy_from_user(&rsp, buf, sizeof(rsp)))
		return -EFAULT;
	mutex_lock(&s->lock);
	if (s->state != ST_TAKEN || le32_to_cpu(rsp.seq) != s->seq) {
		mutex_unlock(&s->lock);
		return -EPROTO; /* no transfer waits for this answer (a late one after a timeout) */
	}
	if (le32_to_cpu(rsp.len) != s->len || count != sizeof(rsp) + s->len) {
		mutex_unlock(&s->lock);
		return -EINVAL;
	}
	if (copy_from_user(s->rx, buf + sizeof(rsp), s->len)) {
		mutex_unlock(&s->lock);
		return -EFAULT;
	}
	s->state = ST_DONE;
	mutex_unlock(&s->lock);
	wake_up(&s->rsp_wq);
	return count;
}

static __poll_t spisim_poll(struct file *f, poll_table *wait)
{
	struct spisim *s = f->private_data;

	poll_wait(f, &s->req_wq, wait);
	return READ_ONCE(s->state) == ST_PENDING ? EPOLLIN | EPOLLRDNORM : 0;
}

static const struct file_operations spisim_fops = {
	.owner = THIS_MODULE,
	.open = spisim_open,
	.release = spisim_release,
	.read = spisim_read,
	.write = spisim_write,
	.poll = spisim_poll,
	.llseek = no_llseek,
};

/* ---- module ---- */

static int __init spisim_init(void)
{
	struct spi_controller *ctlr;
	struct spisim *s;
	unsigned int cs;
	u8 *tx, *rx;
	int ret;

	if (ncs < 1 || ncs > 8)
		return -EINVAL;
	spisim_pdev = platform_device_register_simple("spi-sim", -1, NULL, 0);
	if (IS_ERR(spisim_pdev))
		return PTR_ERR(spisim_pdev);
	ctlr = spi_alloc_master(&spisim_pdev->dev, sizeof(*s));
	if (!ctlr) {
		ret = -ENOMEM;
		goto err_pdev;
	}
	s = spi_controller_get_devdata(ctlr);
	s->ctlr = ctlr;
	mutex_init(&s->lock);
	init_waitqueue_head(&s->req_wq);
	init_waitqueue_head(&s->rsp_wq);
	s->state = ST_IDLE;
	s->tx = kzalloc(SPISIM_MAX_LEN, GFP_KERNEL);
	s->rx = kzalloc(SPISIM_MAX_LEN, GFP_KERNEL);
	if (!s->tx || !s->rx) {
		ret = -ENOMEM;
		goto err_ctlr;
	}
	ctlr->bus_num = -1;
	ctlr->num_chipselect = (u16)ncs;
	ctlr->mode_bits = SPI_CPOL | SPI_CPHA | SPI_CS_HIGH;
	ctlr->bits_per_word_mask = SPI_BPW_MASK(8);
	ctlr->min_speed_hz = 100000;
	ctlr->max_speed_hz = 50000000;
	ctlr->transfer_one_message = spisim_transfer_one_message;
	ctlr->max_transfer_size = spisim_max_size;
	ctlr->max_message_size = spisim_max_size;
	spisim = s;
	ret = spi_register_controller(ctlr);
	if (ret)
		goto err_ctlr;
	for (cs = 0; cs < ncs; cs++) {
		struct spi_board_info bi = {
			.modalias = "spi-sim-dev",
			.max_speed_hz = 24000000,
			.chip_select = (u16)cs,
			.mode = SPI_MODE_3,
		};
		if (!spi_new_device(ctlr, &bi)) {
			ret = -ENODEV;
			goto err_reg;
		}
	}
	s->misc.minor = MISC_DYNAMIC_MINOR;
	s->misc.name = "spi-sim";
	s->misc.fops = &spisim_fops;
	s->misc.mode = 0600;
	ret = misc_register(&s->misc);
	if (ret)
		goto err_reg;
	dev_info(&spisim_pdev->dev, "SPI bus %d, %u chip selects, transfers on /dev/spi-sim\n",
		 ctlr->bus_num, ncs);
	return 0;

err_reg:
	tx = s->tx;
	rx = s->rx;
	spisim = NULL;
	spi_unregister_controller(ctlr); /* drops the controller and s with it */
	kfree(tx);
	kfree(rx);
	platform_device_unregister(spisim_pdev);
	return ret;
err_ctlr:
	kfree(s->tx);
	kfree(s->rx);
	spisim = NULL;
	spi_controller_put(ctlr);
err_pdev:
	platform_device_unregister(spisim_pdev);
	return ret;
}

static void __exit spisim_exit(void)
{
	struct spisim *s = spisim;
	u8 *tx = s->tx, *rx = s->rx;

	misc_deregister(&s->misc);
	spi_unregister_controller(s->ctlr);
	kfree(tx);
	kfree(rx);
	platform_device_unregister(spisim_pdev);
}

module_init(spisim_init);
module_exit(spisim_exit);
MODULE_DESCRIPTION("SPI controller answered from user space (sins-imu tests/vm)");
MODULE_LICENSE("GPL");
