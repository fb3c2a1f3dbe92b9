/* What the traced programs share: a 128x128 freeglut window, an idle callback that redraws, two frames and an
 * exit after the second glutSwapBuffers, a symmetric orthographic projection, and a sphere drawn in immediate
 * mode (freeglut 3.4's glutSolidSphere draws from client arrays). Each program is still one .c file that
 * includes this header; the GL calls each makes are its own. */
#ifndef TWO_FRAMES_H
#define TWO_FRAMES_H

#include <GL/freeglut.h>
#include <math.h>

#define PI 3.14159265f

static int frames = 0; /* frames drawn so far */

/* Open the program's window: glutInit, the display mode, 128x128 pixels, the title. */
static inline void open_window(int *argc, char **argv, const char *title, unsigned int mode)
{
    glutInit(argc, argv);
    glutInitDisplayMode(mode);
    glutInitWindowSize(128, 128);
    glutCreateWindow(title);
}

static inline void idle(void)
{
    glutPostRedisplay();
}

/* Register the callbacks and enter freeglut's loop, which end_frame leaves after the second frame. */
static inline void run(void (*display)(void), void (*reshape)(int, int))
{
    glutDisplayFunc(display);
    glutReshapeFunc(reshape);
    glutIdleFunc(idle);
    glutMainLoop();
}

/* The end of display: show the frame, and leave the loop after the second. */
static inline void end_frame(void)
{
    glutSwapBuffers();
    if (++frames == 2)
        glutLeaveMainLoop();
}

/* The viewport and an orthographic projection of x, y in [-half, half] and z in [-depth, depth]; the modelview
 * reset to the identity. */
static inline void ortho(int w, int h, double half, double depth)
{
    glViewport(0, 0, w, h);
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    glOrtho(-half, half, -half, half, -depth, depth);
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
}

/* A sphere of radius r as triangle strips between latitude rings, the normal of each vertex its direction. */
static inline void sphere(float r, int slices, int stacks)
{
    for (int i = 0; i < stacks; ++i) {
        float a0 = PI * ((float)i / stacks - 0.5f), a1 = PI * ((float)(i + 1) / stacks - 0.5f);
        glBegin(GL_TRIANGLE_STRIP);
        for (int j = 0; j <= slices; ++j) {
            float b = 2.0f * PI * (float)j / slices;
            float x1 = cosf(a1) * cosf(b), y1 = sinf(a1), z1 = cosf(a1) * sinf(b);
            float x0 = cosf(a0) * cosf(b), y0 = sinf(a0), z0 = cosf(a0) * sinf(b);
            glNormal3f(x1, y1, z1);
            glVertex3f(r * x1, r * y1, r * z1);
            glNormal3f(x0, y0, z0);
            glVertex3f(r * x0, r * y0, r * z0);
        }
        glEnd();
    }
}

#endif
