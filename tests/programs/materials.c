/* materials: four spheres in a 2x2 grid, each with its own glMaterialfv set (the Red Book's material.c, cut
 * down), lit by one directional light and the global ambient light. Frames 0 and 1 are the same picture: the
 * second starts from the state the first left (the last sphere's material). */
#include <GL/freeglut.h>
#include <math.h>

#define PI 3.14159265f

static int frames = 0;

/* A sphere of radius r as triangle strips between latitude rings, the normal of each vertex its direction. */
static void sphere(float r, int slices, int stacks)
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

static void place(float x, float y, const GLfloat *ambient, const GLfloat *diffuse, const GLfloat *specular,
                  GLfloat shininess, const GLfloat *emission)
{
    glPushMatrix();
    glTranslatef(x, y, 0.0f);
    glMaterialfv(GL_FRONT, GL_AMBIENT, ambient);
    glMaterialfv(GL_FRONT, GL_DIFFUSE, diffuse);
    glMaterialfv(GL_FRONT, GL_SPECULAR, specular);
    glMaterialfv(GL_FRONT, GL_SHININESS, &shininess);
    glMaterialfv(GL_FRONT, GL_EMISSION, emission);
    sphere(0.8f, 20, 12);
    glPopMatrix();
}

static void display(void)
{
    const GLfloat none[] = {0.0f, 0.0f, 0.0f, 1.0f}, white[] = {1.0f, 1.0f, 1.0f, 1.0f};
    const GLfloat red[] = {0.8f, 0.1f, 0.1f, 1.0f}, green_ambient[] = {0.1f, 0.4f, 0.1f, 1.0f};
    const GLfloat blue[] = {0.2f, 0.3f, 0.9f, 1.0f}, grey_specular[] = {0.5f, 0.5f, 0.5f, 1.0f};
    const GLfloat warm_emission[] = {0.3f, 0.15f, 0.0f, 1.0f}, yellow[] = {0.7f, 0.7f, 0.2f, 1.0f};
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    place(-1.0f, 1.0f, none, red, none, 0.0f, none);               /* diffuse only */
    place(1.0f, 1.0f, green_ambient, red, white, 100.0f, none);    /* ambient, diffuse, a sharp highlight */
    place(-1.0f, -1.0f, none, blue, grey_specular, 5.0f, none);    /* a broad highlight */
    place(1.0f, -1.0f, none, yellow, none, 0.0f, warm_emission);   /* emission */
    glutSwapBuffers();
    if (++frames == 2)
        glutLeaveMainLoop();
}

static void reshape(int w, int h)
{
    glViewport(0, 0, w, h);
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    glOrtho(-2.0, 2.0, -2.0, 2.0, -10.0, 10.0);
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
}

static void idle(void)
{
    glutPostRedisplay();
}

int main(int argc, char **argv)
{
    const GLfloat light_position[] = {1.0f, 1.0f, 2.0f, 0.0f};
    const GLfloat light_diffuse[] = {1.0f, 1.0f, 1.0f, 1.0f}, model_ambient[] = {0.3f, 0.3f, 0.3f, 1.0f};
    glutInit(&argc, argv);
    glutInitDisplayMode(GLUT_DOUBLE | GLUT_RGB | GLUT_DEPTH);
    glutInitWindowSize(128, 128);
    glutCreateWindow("materials");
    glEnable(GL_DEPTH_TEST);
    glLightfv(GL_LIGHT0, GL_POSITION, light_position);
    glLightfv(GL_LIGHT0, GL_DIFFUSE, light_diffuse);
    glLightfv(GL_LIGHT0, GL_SPECULAR, light_diffuse);
    glLightModelfv(GL_LIGHT_MODEL_AMBIENT, model_ambient);
    glEnable(GL_LIGHTING);
    glEnable(GL_LIGHT0);
    glutDisplayFunc(display);
    glutReshapeFunc(reshape);
    glutIdleFunc(idle);
    glutMainLoop();
    return 0;
}
